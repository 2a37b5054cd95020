// sift fit INPUT... --model NAME: calibrate a process model to DEM runs or measured passings (jointly over
// all designs), with uncertainties and a leave-one-design-out check; writes fit.json.
// sift fit --list-models: the models and their parameters.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "json_out.hpp"
#include "sift/calibration/data_set.hpp"
#include "sift/calibration/determination.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/core/errors.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::app {
namespace {

struct FitOptions {
  std::vector<std::string> inputs;
  std::string model;
  std::string output = "fit.json";
  bool json = false;
  bool list_models = false;
  bool along_deck = false;
  bool p_attempt = false;
  bool attempts_per_m = false;
  bool attempt_kinds = false;
  bool model_error = false;
  bool no_overall = false;
  bool no_leave_one_out = false;
  std::string global = "direct-l";
};

std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

nlohmann::json models_json() {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& m : process_models::model_registry()) {
    nlohmann::json params = nlohmann::json::array();
    for (const auto& p : m.parameters) {
      params.push_back({{"name", p.name},
                        {"unit", p.unit},
                        {"lower", p.lower},
                        {"upper", p.upper},
                        {"default", p.default_value},
                        {"description", p.description}});
    }
    list.push_back({{"name", m.name}, {"description", m.description}, {"parameters", params}});
  }
  return {{"models", list}};
}

void list_models(bool json) {
  if (json) {
    std::printf("%s\n", models_json().dump(2).c_str());
    return;
  }
  for (const auto& m : process_models::model_registry()) {
    std::printf("%s\n  %s\n", m.name.c_str(), m.description.c_str());
    for (const auto& p : m.parameters) {
      std::printf("    %-30s %-4s [%s, %s] default %s\n", p.name.c_str(), p.unit.c_str(),
                  fmt(p.lower).c_str(), fmt(p.upper).c_str(), fmt(p.default_value).c_str());
    }
  }
}

void print_table(const calibration::FitResult& f) {
  std::printf("model %s: %d points, %d dof, R^2 %s, RMSE %s %% points, AIC %s\n", f.model.c_str(), f.n_points,
              f.dof, fmt(f.r2, "%.4f").c_str(), fmt(100.0 * f.rmse, "%.3f").c_str(),
              fmt(f.aic, "%.2f").c_str());
  std::printf("%-30s %12s %12s %27s %s\n", "parameter", "value", "std error",
              (fmt(100.0 * f.confidence, "%.0f") + "% interval").c_str(), "unit");
  int undetermined = 0;
  for (const auto& p : f.parameters) {
    const std::string ci = "[" + fmt(p.ci_low, "%.5g") + ", " + fmt(p.ci_high, "%.5g") + "]";
    const auto det = calibration::assess_parameter(p.descriptor, p.value, p.std_error, p.ci_low, p.ci_high);
    const std::string mark =
        det.determined() ? "" : "   NOT DETERMINED: " + calibration::describe_flags(det.flags);
    undetermined += det.determined() ? 0 : 1;
    std::printf("%-30s %12s %12s %27s %s%s\n", p.descriptor.name.c_str(), fmt(p.value, "%.5g").c_str(),
                fmt(p.std_error, "%.3g").c_str(), ci.c_str(), p.descriptor.unit.c_str(), mark.c_str());
  }
  if (undetermined > 0)
    std::printf(
        "warning: %d parameter(s) not determined by the data: their values are not results "
        "(docs/models.md, \"Parameters the data do not determine\")\n",
        undetermined);
  if (!f.identifiable) std::printf("warning: the data do not determine all parameters (singular Jacobian)\n");
  if (!f.leave_one_out.empty()) {
    std::printf("\nleave one design out (refit without it, predict it): RMSE of %% passing per class\n");
    for (const auto& l : f.leave_one_out)
      std::printf("  %-24s %s %% points\n", l.design.c_str(), fmt(l.rmse_percentage_points, "%.3f").c_str());
  }
  // The model discrepancy learned from those folds (docs/models.md, "Model discrepancy").
  const auto& d = f.discrepancy.passing;
  if (d.available)
    std::printf(
        "model discrepancy (cloglog ln(-ln(1 - P)) of the passing P, from %d held-out designs, %d class "
        "points): sigma = "
        "sqrt(%s^2 + (%s x distance in spans)^2), t %s; sift predict adds it to its total band\n",
        d.designs, d.points, fmt(d.s0, "%.3g").c_str(), fmt(d.s1, "%.3g").c_str(), fmt(d.t, "%.3g").c_str());
  else
    std::printf("model discrepancy: none (needs the leave-one-design-out check of three or more designs)\n");
}

void run_fit(const FitOptions& o) {
  if (o.list_models) {
    list_models(o.json);
    return;
  }
  if (o.model.empty())
    throw core::InputError("--model", "(missing)", "a model name (see sift fit --list-models)");
  if (o.inputs.empty()) throw core::InputError("INPUT", "(none)", "one or more run files or CSV files");
  const auto model = process_models::find_model(o.model);
  std::vector<calibration::DesignData> data;
  for (const auto& path : o.inputs) {
    auto part = load_data_file(path);
    data.insert(data.end(), part.begin(), part.end());
  }
  calibration::FitOptions fo;
  fo.terms.overall = !o.no_overall;
  fo.terms.along_deck = o.along_deck;
  fo.terms.p_attempt = o.p_attempt;
  fo.terms.attempts_per_m = o.attempts_per_m;
  fo.terms.attempt_kinds = o.attempt_kinds;
  fo.model_error = o.model_error;
  fo.leave_one_out = !o.no_leave_one_out;
  if (o.global == "direct-l") {
    fo.solver.global = calibration::GlobalAlgorithm::kDirectL;
  } else if (o.global == "mlsl") {
    fo.solver.global = calibration::GlobalAlgorithm::kMlsl;
  } else {
    throw core::InputError("--global", o.global, "direct-l or mlsl");
  }
  const auto fit = calibration::fit_model(model, data, fo);
  const auto file = calibration::fit_file_json(fit, data, o.output);
  {
    std::ofstream out(o.output, std::ios::binary | std::ios::trunc);
    if (!out) throw core::InputError("-o", o.output, "a writable path");
    out << file.dump(2) << "\n";
    if (!out) throw core::RuntimeFailure("could not write " + o.output);
  }
  if (o.json) {
    std::printf("%s\n", calibration::fit_to_json(fit).dump(2).c_str());
  } else {
    print_table(fit);
    std::printf("\nwrote %s\n", o.output.c_str());
  }
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto o = std::make_shared<FitOptions>();
  auto* c =
      app.add_subcommand("fit", "Calibrate a process model to DEM runs (run.h5) or measured passings (CSV)");
  c->add_option("inputs", o->inputs,
                "run files (RUN.h5), CSV files of measured passings, probe results (sift passage --json) and "
                "study or exploration summaries (summaries/NAME.json)");
  c->add_option("--model", o->model, "model name (sift fit --list-models)");
  c->add_option("-o,--output", o->output, "fit file to write (default fit.json)");
  c->add_flag("--json", o->json, "print one JSON document");
  c->add_flag("--list-models", o->list_models, "list the models and their parameters");
  c->add_flag("--along-deck", o->along_deck, "also fit the along-deck distribution (where observed)");
  c->add_flag("--p-attempt", o->p_attempt, "also fit the DEM probability per attempt (run files)");
  c->add_flag("--attempts-per-m", o->attempts_per_m,
              "also fit the DEM attempts per metre per class, weighted by their intervals (run files)");
  c->add_flag("--attempt-kinds", o->attempt_kinds,
              "also fit the DEM landings and crossings apart: each kind's p per attempt and attempts per "
              "metre per class, weighted by their intervals (runs that tell them apart)");
  c->add_flag("--model-error", o->model_error,
              "weight the overall passings by their binomial variance plus the model's own error, estimated "
              "from the residuals (docs/models.md, \"Calibration\")");
  c->add_flag("--no-overall", o->no_overall, "leave the overall passing per class out of the objective");
  c->add_flag("--no-leave-one-out", o->no_leave_one_out, "skip the leave-one-design-out check");
  c->add_option("--global", o->global, "global stage: direct-l (default) or mlsl");
  c->callback([o] { run_fit(*o); });
}

}  // namespace sift::app
