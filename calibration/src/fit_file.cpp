#include "sift/calibration/fit_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "sift/calibration/determination.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/paths.hpp"
#include "sift/core/units.hpp"

namespace sift::calibration {
namespace {

using core::units::to_mm;
using nlohmann::json;

// The most degrees of freedom a fit can have (points minus parameters); beyond it the t multiplier is the
// normal quantile to all digits anyway.
constexpr std::int64_t kMaxDof = 1'000'000'000;

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

json number(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

json per_class(const std::vector<ClassComparison>& cc) {
  json a = json::array();
  for (const auto& c : cc) {
    a.push_back({{"diameter_mm", to_mm(c.diameter)},
                 {"observed_percent", number(c.observed_percent)},
                 {"predicted_percent", number(c.predicted_percent)},
                 {"error_percentage_points", number(c.predicted_percent - c.observed_percent)}});
  }
  return a;
}

}  // namespace

json fit_to_json(const FitResult& fit) {
  json params = json::object();
  for (const auto& p : fit.parameters) {
    params[p.descriptor.name] = {{"value", number(p.value)},   {"std_error", number(p.std_error)},
                                 {"ci_low", number(p.ci_low)}, {"ci_high", number(p.ci_high)},
                                 {"unit", p.descriptor.unit},  {"lower", p.descriptor.lower},
                                 {"upper", p.descriptor.upper}};
    // Keys added with the flags (docs/models.md, "Parameters the data do not determine").
    const auto det = assess_parameter(p.descriptor, p.value, p.std_error, p.ci_low, p.ci_high);
    params[p.descriptor.name]["determined"] = det.determined();
    params[p.descriptor.name]["flags"] = det.flags;
  }
  json terms = json::array();
  if (fit.terms.overall) terms.push_back("overall");
  if (fit.terms.along_deck) terms.push_back("along-deck");
  if (fit.terms.p_attempt) terms.push_back("p-attempt");
  if (fit.terms.attempts_per_m) terms.push_back("attempts-per-m");
  if (fit.terms.attempt_kinds) terms.push_back("attempt-kinds");
  json loo = json::array();
  for (const auto& l : fit.leave_one_out) {
    loo.push_back({{"design", l.design},
                   {"rmse_percentage_points", number(l.rmse_percentage_points)},
                   {"per_class", per_class(l.classes)}});
  }
  json cov_names = json::array(), cov_log = json::array(), cov_rows = json::array();
  const std::size_t k = fit.parameters.size();
  for (std::size_t a = 0; a < k; ++a) {
    cov_names.push_back(fit.parameters[a].descriptor.name);
    cov_log.push_back(fit.parameters[a].descriptor.log_scale);
    json row = json::array();
    for (std::size_t b = 0; b < k; ++b)
      row.push_back(fit.working_covariance.size() == k * k ? number(fit.working_covariance[a * k + b])
                                                           : json(nullptr));
    cov_rows.push_back(row);
  }
  json out = {{"model", fit.model},
              {"parameters", params},
              {"covariance", {{"names", cov_names}, {"log_scale", cov_log}, {"working", cov_rows}}},
              {"parameter_order",
               [&] {
                 json a = json::array();
                 for (const auto& p : fit.parameters) a.push_back(p.descriptor.name);
                 return a;
               }()},
              {"confidence", fit.confidence},
              {"r2", number(fit.r2)},
              {"rmse", number(fit.rmse)},
              {"rmse_percentage_points", number(100.0 * fit.rmse)},
              {"aic", number(fit.aic)},
              {"chi2", number(fit.chi2)},
              {"n_points", fit.n_points},
              {"dof", fit.dof},
              {"residual_variance", number(fit.residual_variance)},
              // key added 2026-12-25: the model error the weights carried (null: binomial weights alone)
              {"model_error_percentage_points", number(100.0 * fit.model_error)},
              {"identifiable", fit.identifiable},
              {"terms", terms},
              {"evaluations", fit.evaluations},
              {"local_algorithm", fit.local_algorithm},
              {"leave_one_out", loo},
              {"domain", fit.domain.empty() ? json(nullptr) : domain_to_json(fit.domain)}};
  // Key added with the model discrepancy (calibration/discrepancy.hpp): null without one.
  out["discrepancy"] = fit.discrepancy.available() ? discrepancy_to_json(fit.discrepancy) : json(nullptr);
  return out;
}

json fit_file_json(const FitResult& fit, const std::vector<DesignData>& data, const std::string& fit_path) {
  json j = fit_to_json(fit);
  j["sift_version"] = SIFT_VERSION;
  json designs = json::array();
  for (std::size_t k = 0; k < data.size(); ++k) {
    const auto& d = data[k];
    json classes = json::array();
    for (const auto& c : d.observed.classes) {
      json cj = {{"diameter_mm", to_mm(c.diameter)}, {"fed", c.fed_count}, {"passed", c.passed_count}};
      if (!c.along_deck_fraction.empty()) cj["along_deck_fraction"] = c.along_deck_fraction;
      classes.push_back(cj);
    }
    json dj = {{"design", d.name},
               {"source", core::path_relative_to_file(d.source, fit_path)},
               {"aperture_x_mm", to_mm(d.design.aperture_x)},
               {"aperture_y_mm", to_mm(d.design.aperture_y)},
               {"bar_x_mm", to_mm(d.design.bar_x)},
               {"bar_y_mm", to_mm(d.design.bar_y)},
               {"length_mm", to_mm(d.design.length)},
               {"segments", d.segments},
               {"classes", classes}};
    if (k < fit.fitted.size()) dj["fitted_per_class"] = per_class(fit.fitted[k]);
    if (!d.probe.empty()) {
      json probe = json::array();
      for (const auto& a : d.probe)
        probe.push_back({{"diameter_mm", to_mm(a.diameter)},
                         {"attempts", a.attempts},
                         {"passes", a.passes},
                         {"dispersion", a.dispersion}});
      dj["probe"] = probe;
    }
    designs.push_back(dj);
  }
  j["data"] = designs;
  return j;
}

FittedModel parse_fit_json(const std::string& text, const std::string& origin) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond double's range (1e400), which the JSON grammar
    // allows but a double cannot hold (docs/testing.md, "Fuzzing").
    throw core::InputError(origin, "(not JSON)", std::string("a fit.json written by sift fit: ") + e.what());
  }
  FittedModel f;
  if (!j.is_object() || !j.contains("model") || !j["model"].is_string())
    throw core::InputError(origin + ": model", "(missing)", "a model name string");
  f.model = j["model"].get<std::string>();
  if (!j.contains("parameters") || !j["parameters"].is_object())
    throw core::InputError(origin + ": parameters", "(missing)", "an object name -> {value, ...}");
  for (const auto& [name, p] : j["parameters"].items()) {
    const json* v = p.is_object() && p.contains("value") ? &p["value"] : nullptr;
    if (!v || !v->is_number())
      throw core::InputError(origin + ": parameters." + name + ".value", v ? v->dump() : "(missing)",
                             "a number");
    f.parameters.emplace_back(name, v->get<double>());
  }
  // dof and confidence set the t multiplier of every interval: present, they must be usable, rather than
  // quietly ignored (a string "3") or wrapped (an integer beyond int).
  if (j.contains("dof")) {
    const json& d = j["dof"];
    if (!d.is_number_integer() || d.get<std::int64_t>() < 0 || d.get<std::int64_t>() > kMaxDof ||
        (d.is_number_unsigned() && d.get<std::uint64_t>() > static_cast<std::uint64_t>(kMaxDof)))
      throw core::InputError(origin + ": dof", d.dump(),
                             "an integer in [0, " + std::to_string(kMaxDof) + "]");
    f.dof = static_cast<int>(d.get<std::int64_t>());
  }
  if (j.contains("confidence")) {
    const json& c = j["confidence"];
    if (!c.is_number() || !(c.get<double>() > 0 && c.get<double>() < 1))
      throw core::InputError(origin + ": confidence", c.dump(), "a number in (0, 1)");
    f.confidence = c.get<double>();
  }
  // Fits written before domains were recorded have none: their predictions say so.
  if (j.contains("domain") && !j["domain"].is_null()) f.domain = domain_from_json(j["domain"], origin);
  // Nor a discrepancy before it was learned: their predictions have no total band, and say so.
  if (j.contains("discrepancy") && !j["discrepancy"].is_null())
    f.discrepancy = discrepancy_from_json(j["discrepancy"], origin);
  if (j.contains("covariance") && !j["covariance"].is_null()) {
    const json& c = j["covariance"];
    const std::string where = origin + ": covariance";
    if (!c.is_object() || !c.contains("names") || !c["names"].is_array() || !c.contains("working") ||
        !c["working"].is_array())
      throw core::InputError(where, c.dump().substr(0, 80), "{names: [...], working: [[...]]}");
    for (const auto& n : c["names"]) {
      if (!n.is_string()) throw core::InputError(where + ".names", n.dump(), "parameter names");
      const std::string name = n.get<std::string>();
      if (std::find(f.covariance_names.begin(), f.covariance_names.end(), name) != f.covariance_names.end())
        throw core::InputError(where + ".names", "\"" + name + "\" twice", "each parameter once");
      f.covariance_names.push_back(name);
    }
    const std::size_t k = f.covariance_names.size();
    if (c["working"].size() != k)
      throw core::InputError(where + ".working", std::to_string(c["working"].size()) + " rows",
                             std::to_string(k) + " rows");
    bool any_null = false;
    for (const auto& row : c["working"]) {
      if (!row.is_array() || row.size() != k)
        throw core::InputError(where + ".working", row.dump().substr(0, 80),
                               std::to_string(k) + " numbers (or null)");
      for (const auto& x : row) {
        if (x.is_null()) {
          any_null = true;
          f.working_covariance.push_back(std::nan(""));
        } else if (x.is_number()) {
          f.working_covariance.push_back(x.get<double>());
        } else {
          throw core::InputError(where + ".working", x.dump(), "a number or null");
        }
      }
    }
    // sift fit writes null for a covariance it could not compute (every entry, or those that were not
    // finite): the fit then has no intervals, and the NaN entries say so to every user of it. A covariance
    // of numbers only must be one: a variance >= 0 on the diagonal, symmetric.
    if (!any_null) {
      for (std::size_t a = 0; a < k; ++a) {
        const double v = f.working_covariance[a * k + a];
        if (!(v >= 0))
          throw core::InputError(where + ".working[" + std::to_string(a) + "][" + std::to_string(a) + "]",
                                 fmt(v), "a variance >= 0");
      }
      for (std::size_t a = 0; a < k; ++a)
        for (std::size_t b = a + 1; b < k; ++b) {
          const double x = f.working_covariance[a * k + b], y = f.working_covariance[b * k + a];
          const double scale = std::sqrt(f.working_covariance[a * k + a] * f.working_covariance[b * k + b]);
          if (!(std::abs(x - y) <= 1e-9 * std::max({std::abs(x), std::abs(y), scale})))
            throw core::InputError(where + ".working[" + std::to_string(a) + "][" + std::to_string(b) + "]",
                                   fmt(x),
                                   "the value of working[" + std::to_string(b) + "][" + std::to_string(a) +
                                       "] = " + fmt(y) + " (a covariance is symmetric)");
        }
    }
  }
  return f;
}

FittedModel read_fit_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError("fit file", path, "a readable fit.json");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_fit_json(ss.str(), path);
}

ParameterCovariance parameter_covariance(const process_models::ModelEntry& model, const FittedModel& fitted,
                                         const std::string& origin) {
  ParameterCovariance cov;
  const std::size_t k = model.parameters.size();
  if (fitted.working_covariance.size() != k * k || fitted.dof <= 0) return cov;  // fits without intervals
  std::vector<std::size_t> at(k);
  for (std::size_t a = 0; a < k; ++a)
    at[a] = model.parameter_index(fitted.covariance_names.at(a), origin + ": covariance.names");
  cov.working.assign(k * k, 0.0);
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = 0; b < k; ++b) cov.working[at[a] * k + at[b]] = fitted.working_covariance[a * k + b];
  cov.t = t_multiplier(fitted.confidence, fitted.dof);
  return cov;
}

std::vector<double> parameter_vector(const process_models::ModelEntry& model, const FittedModel& fitted,
                                     const std::string& origin) {
  std::vector<double> v(model.parameters.size(), std::nan(""));
  for (const auto& [name, value] : fitted.parameters)
    v[model.parameter_index(name, origin + ": parameters")] = value;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (std::isnan(v[k]))
      throw core::InputError(origin + ": parameters." + model.parameters[k].name, "(missing)",
                             "a value for every parameter of " + model.name);
  }
  process_models::check_parameters(model.parameters, v);
  // A covariance over other parameters than the model's would be dropped without a word by its readers
  // (sift predict, optimize), and the predictions would come without their intervals: refuse it.
  const std::size_t k = model.parameters.size();
  if (!fitted.covariance_names.empty()) {
    if (fitted.covariance_names.size() != k)
      throw core::InputError(origin + ": covariance.names",
                             std::to_string(fitted.covariance_names.size()) + " names",
                             "the " + std::to_string(k) + " parameters of " + model.name + ", each once");
    for (const auto& name : fitted.covariance_names)
      model.parameter_index(name, origin + ": covariance.names");
  }
  return v;
}

}  // namespace sift::calibration
