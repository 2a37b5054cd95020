// sift predict (FIT.json | --model NAME [--param NAME=VALUE ...]) DESIGN.toml [--vary KEY=FROM:TO:N]:
// passings per size class, along the deck, and the partition summary of a design, from a fitted (or
// hand-parameterised) process model; --vary sweeps one design key or the feed rate. --csv FILE also writes
// the prediction as measured-data CSV (core::format_measured_csv) with --csv-fed particles per class, so that
// `sift fit` reads back everything the model read from the case.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sift/calibration/bands.hpp"
#include "sift/calibration/discrepancy.hpp"
#include "sift/calibration/domain.hpp"
#include "sift/calibration/efficiency_curve.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/core/case_schema.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/case.hpp"
#include "sift/io/measured_csv.hpp"
#include "sift/process_models/partition.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::app {
namespace {

using core::units::to_mm;
using nlohmann::json;

struct PredictOptions {
  std::vector<std::string> files;
  std::string model;
  std::vector<std::string> params;
  std::string vary;
  bool json = false;
  std::string csv;       // measured-data CSV of the prediction, when set
  double csv_fed = 1e6;  // particles fed per class behind the CSV's counts
};

double parse_number(const std::string& text, const std::string& field, const std::string& allowed) {
  double v = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
    throw core::InputError(field, text, allowed);
  return v;
}

struct Sweep {
  const core::CaseKey* key;  // one of core::sweepable_keys()
  std::vector<double> values;
};

Sweep parse_vary(const std::string& spec) {
  const auto keys = core::sweepable_keys();
  std::string names;
  for (const auto* k : keys) names += (names.empty() ? "" : ", ") + std::string(k->key);
  const auto eq = spec.find('=');
  const std::string key = spec.substr(0, eq);
  const core::CaseKey* found = nullptr;
  for (const auto* k : keys)
    if (key == k->key) found = k;
  if (!found)
    throw core::InputError("--vary", key.empty() ? spec : key, "KEY=FROM:TO:N with KEY one of " + names);
  const std::string range = eq == std::string::npos ? "" : spec.substr(eq + 1);
  const auto c1 = range.find(':');
  const auto c2 = c1 == std::string::npos ? std::string::npos : range.find(':', c1 + 1);
  const std::string form = "--vary " + key;
  if (c2 == std::string::npos)
    throw core::InputError(form, range.empty() ? "(no range)" : range, "FROM:TO:N");
  const std::string bounds = core::format_range(found->range);
  const double from = parse_number(range.substr(0, c1), form + " FROM", "a number in " + bounds);
  const double to = parse_number(range.substr(c1 + 1, c2 - c1 - 1), form + " TO", "a number in " + bounds);
  const double nd = parse_number(range.substr(c2 + 1), form + " N", "a whole number in [1, 10000000]");
  if (nd != std::floor(nd) || nd < 1 || nd > 1e7)
    throw core::InputError(form + " N", range.substr(c2 + 1), "a whole number in [1, 10000000]");
  for (double v : {from, to})
    if (!found->range.contains(v)) throw core::InputError(form, range, "FROM and TO in " + bounds);
  Sweep s{found, {}};
  const auto n = static_cast<std::size_t>(nd);
  s.values.resize(n);
  for (std::size_t k = 0; k < n; ++k) s.values[k] = n == 1 ? from : from + (to - from) * k / (n - 1);
  return s;
}

struct Prediction {
  core::PassingResult passing;
  process_models::PartitionSummary summary;
  calibration::PredictionBands bands;  // has_bands false: no covariance (a --model or --param prediction)
  /// Where the design lies against the fit's calibration data; empty for a --model prediction and for a
  /// fit file written before domains were recorded.
  std::optional<calibration::DomainCheck> domain;
  /// The total band: parameter band plus the fit's model discrepancy at the design's distance from the
  /// calibration designs; empty without a discrepancy in the fit file (or without a domain to measure
  /// the distance in).
  std::optional<calibration::PredictionBands> total;
  const calibration::Discrepancy* discrepancy = nullptr;  // the fit's, with total
  /// What the model says a DEM run would count, per class (the keys of `sift attempts --json`): empty
  /// for a model without an attempt rate.
  process_models::ModelAttempts attempts;
};

/// What a prediction needs of its fit beyond the parameters.
struct FitContext {
  calibration::ParameterCovariance cov;  // empty: no intervals
  calibration::FitDomain domain;         // empty: none known
  calibration::Discrepancy discrepancy;  // unavailable: no total band
};

/// `with_bands` false: the point prediction and its domain only, for outputs that show no band (the text
/// and CSV sweeps), which then cost one model evaluation a design instead of 2k + 1.
Prediction predict(const process_models::ModelEntry& m, const std::vector<double>& theta,
                   const FitContext& fc, const core::Case& c, const core::ScreenDesign& design,
                   bool with_bands = true) {
  const auto& domain = fc.domain;
  Prediction p;
  static const calibration::ParameterCovariance kNoCovariance;
  p.bands = calibration::predict_with_bands(m, theta, with_bands ? fc.cov : kNoCovariance, design, c.feed,
                                            c.run.segments);
  p.passing = p.bands.prediction;
  const auto d = c.feed.diameters();
  const auto e = p.passing.partition_to_oversize();
  p.summary = process_models::summarize_partition(d, e);
  if (!domain.empty()) p.domain = calibration::check_domain(domain, m, theta, design, c.feed, c.run.segments);
  if (with_bands && p.domain && fc.discrepancy.available())
    p.total = calibration::total_bands(p.bands, fc.discrepancy, p.domain->distance_spans);
  if (p.total) p.discrepancy = &fc.discrepancy;
  if (with_bands) p.attempts = process_models::model_attempts(m, design, c.feed, theta, c.run.segments);
  return p;
}

json number(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

json result_json(const Prediction& p) {
  json classes = json::array();
  const bool bands = p.bands.has_bands;
  for (std::size_t k = 0; k < p.passing.classes.size(); ++k) {
    const auto& c = p.passing.classes[k];
    json cj = {{"diameter_mm", to_mm(c.diameter)},
               {"percent_passing", 100.0 * c.fraction_passing},
               {"along_deck_fraction", c.along_deck_fraction}};
    if (bands) {
      const auto& b = p.bands.classes[k];
      cj["percent_passing_ci_low"] = number(100.0 * b.passing.low);
      cj["percent_passing_ci_high"] = number(100.0 * b.passing.high);
      json lo = json::array(), hi = json::array();
      for (const auto& s : b.along_deck) {
        lo.push_back(number(s.low));
        hi.push_back(number(s.high));
      }
      cj["along_deck_fraction_ci_low"] = lo;
      cj["along_deck_fraction_ci_high"] = hi;
    }
    if (p.total) {
      cj["percent_passing_total_low"] = number(100.0 * p.total->classes[k].passing.low);
      cj["percent_passing_total_high"] = number(100.0 * p.total->classes[k].passing.high);
    }
    if (p.domain && k < p.domain->classes.size()) {
      cj["d_over_a"] = p.domain->classes[k].d_over_a;
      cj["in_domain"] = p.domain->classes[k].inside;
    }
    // Keys added 2026-12-25: the model's attempt statistics, named as `sift attempts --json` names the
    // DEM's, so that the two compare key by key (docs/user-guide.md, "sift predict").
    const auto& a = p.attempts;
    if (k < a.attempts_per_m.size()) {
      cj["attempts_per_m"] = number(a.attempts_per_m[k]);
      cj["p_per_attempt"] = number(a.p_per_attempt[k]);
    }
    if (a.kinds && k < a.kinds->p_landing.size()) {
      cj["landings_per_m"] = number(a.kinds->landings_per_m[k]);
      cj["p_landing"] = number(a.kinds->p_landing[k]);
      cj["crossings_per_m"] = number(a.kinds->crossings_per_m[k]);
      cj["p_crossing"] = number(a.kinds->p_crossing[k]);
    }
    classes.push_back(std::move(cj));
  }
  const auto& s = p.summary;
  json out = {{"classes", classes},
              {"d50_mm", number(to_mm(s.d50))},
              {"d25_mm", number(to_mm(s.d25))},
              {"d75_mm", number(to_mm(s.d75))},
              {"ep_mm", number(to_mm(s.ep))},
              {"imperfection", number(s.imperfection)},
              {"sharpness", number(s.sharpness)}};
  out["intervals"] = bands;
  out["domain"] = p.domain ? calibration::domain_check_json(*p.domain) : json(nullptr);
  // Keys added with the model discrepancy (docs/models.md, "Model discrepancy"): total_band says whether
  // the *_total_* keys are there; discrepancy, the scale used (null: the fit file has none).
  out["total_band"] = p.total.has_value();
  if (p.total) {
    calibration::add_partition_total_keys(out, *p.total);
  }
  out["discrepancy"] = nullptr;
  if (p.total) {
    const auto& d = *p.discrepancy;
    const double dist = p.domain->distance_spans;
    out["discrepancy"] = {{"distance_spans", number(dist)},
                          {"passing_sigma_cloglog", number(d.passing.sigma(dist))},
                          {"d50_sigma_ln", number(d.d50.sigma(dist))},
                          {"ep_sigma_ln", number(d.ep.sigma(dist))},
                          {"t", number(d.passing.t)}};
  }
  if (bands) {
    const auto& b = p.bands;
    out["d50_mm_ci_low"] = number(to_mm(b.d50.low));
    out["d50_mm_ci_high"] = number(to_mm(b.d50.high));
    out["ep_mm_ci_low"] = number(to_mm(b.ep.low));
    out["ep_mm_ci_high"] = number(to_mm(b.ep.high));
    out["imperfection_ci_low"] = number(b.imperfection.low);
    out["imperfection_ci_high"] = number(b.imperfection.high);
  }
  return out;
}

json curves_json(const Prediction& p) {
  json out = json::object();
  std::vector<double> diam, e = p.passing.partition_to_oversize();
  for (const auto& c : p.passing.classes) diam.push_back(c.diameter);
  using CurveFitter = calibration::EfficiencyCurveFit (*)(std::span<const double>, std::span<const double>);
  for (CurveFitter fitter : {&calibration::fit_whiten, &calibration::fit_plitt}) {
    try {
      const auto f = fitter(diam, e);
      json cj = {{"rmse", f.rmse}};
      for (std::size_t k = 0; k < f.names.size(); ++k) {
        if (f.names[k] == "d50c_m")
          cj["d50c_mm"] = to_mm(f.values[k]);
        else
          cj[f.names[k]] = f.values[k];
      }
      out[f.curve] = cj;
    } catch (const core::InputError&) {
      // too few classes for this curve: leave it out
    }
  }
  return out;
}

std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

/// The CSV's comment line on a design's domain.
std::string domain_note(const std::string& design, const Prediction& p) {
  return "domain of " + design + ": " +
         (p.domain ? calibration::describe_domain(*p.domain) : std::string("unknown (no fit's domain)"));
}

void print_prediction(const Prediction& p) {
  const bool bands = p.bands.has_bands, total = p.total.has_value();
  if (p.domain)
    std::printf("%s%s\n", p.domain->status == "inside" ? "" : "WARNING: ",
                calibration::describe_domain(*p.domain).c_str());
  else
    std::printf("domain: unknown (no fit, or a fit file written before domains were recorded: refit it)\n");
  std::printf(
      "%10s %10s %17s%s   along the deck (passed fraction of the class per segment, feed end first)\n",
      "d_mm", "%passing", bands ? "95% interval" : "", total ? "   95% total band" : "");
  for (std::size_t k = 0; k < p.passing.classes.size(); ++k) {
    const auto& c = p.passing.classes[k];
    const std::string ci = bands ? "[" + fmt(100.0 * p.bands.classes[k].passing.low, "%.2f") + ", " +
                                       fmt(100.0 * p.bands.classes[k].passing.high, "%.2f") + "]"
                                 : "";
    // A passable class beyond the calibrated d/a is marked where it is read.
    const bool out = p.domain && k < p.domain->classes.size() && !p.domain->classes[k].inside;
    const std::string tb = total ? "[" + fmt(100.0 * p.total->classes[k].passing.low, "%.2f") + ", " +
                                       fmt(100.0 * p.total->classes[k].passing.high, "%.2f") + "]"
                                 : "";
    std::printf("%10s %10s %17s", fmt(to_mm(c.diameter)).c_str(),
                fmt(100.0 * c.fraction_passing, "%.2f").c_str(), ci.c_str());
    if (total) std::printf(" %17s", tb.c_str());
    std::printf("%s ", out ? "*" : " ");
    for (double f : c.along_deck_fraction) std::printf(" %.4f", f);
    std::printf("\n");
  }
  const auto& s = p.summary;
  std::printf("partition to oversize: d50 %s mm, d25 %s mm, d75 %s mm, Ep %s mm, imperfection %s\n",
              fmt(to_mm(s.d50)).c_str(), fmt(to_mm(s.d25)).c_str(), fmt(to_mm(s.d75)).c_str(),
              fmt(to_mm(s.ep)).c_str(), fmt(s.imperfection).c_str());
  if (p.domain && std::any_of(p.domain->classes.begin(), p.domain->classes.end(),
                              [](const calibration::ClassCheck& c) { return !c.inside; }))
    std::printf("* d/a outside the calibrated range\n");
  if (bands)
    std::printf("95%% intervals: d50 [%s, %s] mm, Ep [%s, %s] mm, imperfection [%s, %s]\n",
                fmt(to_mm(p.bands.d50.low)).c_str(), fmt(to_mm(p.bands.d50.high)).c_str(),
                fmt(to_mm(p.bands.ep.low)).c_str(), fmt(to_mm(p.bands.ep.high)).c_str(),
                fmt(p.bands.imperfection.low).c_str(), fmt(p.bands.imperfection.high).c_str());
  if (total) {
    const double dist = p.domain->distance_spans;
    std::printf(
        "95%% total bands (parameter + model discrepancy, sigma %s on the cloglog scale at %s spans from the "
        "nearest calibration design): d50 [%s, %s] mm, Ep [%s, %s] mm\n",
        fmt(p.discrepancy->passing.sigma(dist), "%.3g").c_str(), fmt(dist, "%.3g").c_str(),
        fmt(to_mm(p.total->d50.low)).c_str(), fmt(to_mm(p.total->d50.high)).c_str(),
        fmt(to_mm(p.total->ep.low)).c_str(), fmt(to_mm(p.total->ep.high)).c_str());
    if (p.domain->status == "not_represented")
      std::printf("the total band does not answer for the variables the model has no term for\n");
  } else if (bands) {
    std::printf(
        "no total band: the fit has no model discrepancy (written before it was learned, or fewer than "
        "three designs left out in turn): the interval is the parameter uncertainty alone\n");
  }
}

void run_predict(const PredictOptions& o) {
  std::string case_path;
  process_models::ModelEntry model;
  std::vector<double> theta;
  FitContext fc;
  auto& cov = fc.cov;
  auto& domain = fc.domain;
  if (!o.model.empty()) {
    if (o.files.size() != 1)
      throw core::InputError("DESIGN.toml", std::to_string(o.files.size()) + " files",
                             "one case file with --model");
    case_path = o.files[0];
    model = process_models::find_model(o.model);
    theta = model.defaults();
  } else {
    if (o.files.size() != 2)
      throw core::InputError("arguments", std::to_string(o.files.size()) + " files",
                             "FIT.json DESIGN.toml, or --model NAME DESIGN.toml");
    const auto fitted = calibration::read_fit_file(o.files[0]);
    model = process_models::find_model(fitted.model);
    theta = calibration::parameter_vector(model, fitted, o.files[0]);
    case_path = o.files[1];
    domain = fitted.domain;
    fc.discrepancy = fitted.discrepancy;
    // The fit's covariance, in the model's parameter order (fits written before intervals have none).
    cov = calibration::parameter_covariance(model, fitted, o.files[0]);
  }
  for (const auto& p : o.params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos) throw core::InputError("--param", p, "NAME=VALUE");
    const std::size_t k = model.parameter_index(p.substr(0, eq), "--param");
    theta[k] = parse_number(p.substr(eq + 1), "--param " + p.substr(0, eq), "a number");
  }
  // A parameter set by hand is not the fitted one: the fit's covariance says nothing about it.
  if (!o.params.empty()) {
    cov.working.clear();
    fc.discrepancy = {};
  }
  process_models::check_parameters(model.parameters, theta);
  const core::Case c = core::load_case(case_path);
  json params = json::object();
  for (std::size_t k = 0; k < theta.size(); ++k) params[model.parameters[k].name] = theta[k];

  if (!(o.csv_fed > 0) || !(o.csv_fed <= 1e15))
    throw core::InputError("--csv-fed", fmt(o.csv_fed, "%.17g"), "a count in (0, 1e+15]");
  // The CSV's design name: the case's, or the case file's stem when it has none.
  core::ScreenDesign named = c.design;
  if (named.name.empty()) named.name = std::filesystem::path(case_path).stem().string();
  auto write_csv = [&o](const std::vector<core::MeasuredDesign>& designs,
                        const std::vector<std::string>& notes) {
    try {
      core::write_measured_csv(o.csv, designs, notes);
    } catch (const core::InputError& e) {
      if (e.field() != "measured CSV") throw;
      throw core::InputError("--csv", e.value(), e.allowed());
    }
  };

  if (o.vary.empty()) {
    const auto p = predict(model, theta, fc, c, named);
    if (!o.csv.empty())
      write_csv({core::measured_from_prediction(p.passing, c.feed, o.csv_fed)}, {domain_note(named.name, p)});
    if (o.json) {
      json j = result_json(p);
      j["model"] = model.name;
      j["parameters"] = params;
      j["design"] = c.design.name;
      j["segments"] = c.run.segments;
      j["efficiency_curves"] = curves_json(p);
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("model %s, design %s\n", model.name.c_str(),
                  c.design.name.empty() ? case_path.c_str() : c.design.name.c_str());
      print_prediction(p);
    }
    return;
  }
  const Sweep sweep = parse_vary(o.vary);
  if (!o.csv.empty()) {
    // One design per value, named <design>@<key>=<value>.
    std::vector<core::MeasuredDesign> rows;
    std::vector<std::string> notes;
    core::ScreenDesign d = named;
    core::Case cs = c;  // a feed-rate sweep sets its feed
    for (double v : sweep.values) {
      sweep.key->set(d, cs.feed, v);
      d.name = named.name + "@" + std::string(sweep.key->key) + "=" + fmt(v, "%.10g");
      const auto p = predict(model, theta, fc, cs, d, false);
      rows.push_back(core::measured_from_prediction(p.passing, cs.feed, o.csv_fed));
      notes.push_back(domain_note(d.name, p));
    }
    write_csv(rows, notes);
  }
  if (o.json) {
    json list = json::array();
    core::ScreenDesign d = c.design;
    core::Case cs = c;
    for (double v : sweep.values) {
      sweep.key->set(d, cs.feed, v);
      json r = result_json(predict(model, theta, fc, cs, d));
      r["value"] = v;
      list.push_back(std::move(r));
    }
    json j = {{"model", model.name},
              {"parameters", params},
              {"design", c.design.name},
              {"segments", c.run.segments},
              {"key", std::string(sweep.key->key)},
              {"sweep", std::move(list)}};
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("model %s, design %s, varying %s\n", model.name.c_str(), c.design.name.c_str(),
              std::string(sweep.key->key).c_str());
  std::printf("%14s %9s %9s %12s", std::string(sweep.key->key).c_str(), "d50_mm", "ep_mm", "imperfection");
  for (const auto& cl : c.feed.classes)
    std::printf(" %9s", (fmt(to_mm(cl.diameter), "%.3g") + "mm%").c_str());
  std::printf(" %s\n", domain.empty() ? "" : "domain");
  core::ScreenDesign d = c.design;
  core::Case cs = c;
  for (double v : sweep.values) {
    sweep.key->set(d, cs.feed, v);
    const auto p = predict(model, theta, fc, cs, d, false);  // the table shows no band
    std::printf("%14s %9s %9s %12s", fmt(v, "%.6g").c_str(), fmt(to_mm(p.summary.d50)).c_str(),
                fmt(to_mm(p.summary.ep)).c_str(), fmt(p.summary.imperfection).c_str());
    for (const auto& cl : p.passing.classes)
      std::printf(" %9s", fmt(100.0 * cl.fraction_passing, "%.2f").c_str());
    std::printf(" %s\n", p.domain ? p.domain->status.c_str() : "");
  }
}

}  // namespace

void add_predict_command(CLI::App& app) {
  auto o = std::make_shared<PredictOptions>();
  auto* c = app.add_subcommand("predict",
                               "Predict passings of a design with a fitted or parameterised process model");
  c->add_option("files", o->files, "FIT.json DESIGN.toml, or DESIGN.toml with --model")->required();
  c->add_option("--model", o->model, "model name (sift fit --list-models), instead of a fit file");
  // One value per --param, repeated: otherwise the vector option would swallow the case file after it.
  c->add_option("--param", o->params, "NAME=VALUE (SI) overriding a parameter; repeatable")
      ->allow_extra_args(false);
  c->add_option("--vary", o->vary, "KEY=FROM:TO:N: sweep a case-file key over N values");
  c->add_flag("--json", o->json, "print one JSON document");
  c->add_option(
      "--csv", o->csv,
      "also write the prediction as measured-data CSV (every column sift fit reads; with --vary one "
      "design per value)");
  c->add_option("--csv-fed", o->csv_fed, "particles fed per class behind the CSV's counts (default 1e6)");
  c->callback([o] { run_predict(*o); });
}

}  // namespace sift::app
