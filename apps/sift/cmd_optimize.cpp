// sift optimize GOAL.toml [-o DESIGN.toml] [--json] [--verify [--verify-end-time S] [--threads N]]: the
// aperture that meets a target according to a fitted model, written as a case file, and with --verify the
// DEM of that case compared with the prediction's intervals (sift/workflows/optimize.hpp). This file parses
// the flags, calls the workflow and prints its result.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.hpp"
#include "sift/core/units.hpp"
#include "sift/workflows/optimize.hpp"

namespace sift::app {
namespace {

using core::units::to_mm;
using workflows::design_text;
using workflows::predicted_text;
using workflows::target_text;

std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

std::string interval(double lo, double hi, const char* spec = "%.4g") {
  return "[" + fmt(lo, spec) + ", " + fmt(hi, spec) + "]";
}

void print_result(const workflows::OptimizeOutcome& out) {
  const core::Goal& g = out.goal;
  const calibration::CalibratedModel& m = out.model;
  const calibration::OptimizeResult& r = out.result;
  const std::string& design_path = out.design_path;
  const std::optional<workflows::Verification>& v = out.verify;
  std::printf("sift optimize %s: %s\nmodel %s (%s)\n", g.origin.c_str(), target_text(g).c_str(),
              m.model.name.c_str(), m.fit_path.c_str());
  std::printf("design: %s\n", design_text(r.design).c_str());
  std::printf("predicted: %s\n", predicted_text(g, r).c_str());
  const auto& b = r.bands;
  std::printf("%10s %10s %19s", "d_mm", "%passing", b.has_bands ? "95% interval" : "");
  if (v) std::printf(" %12s %19s %7s", "DEM %pass", "DEM 95% interval", "inside");
  std::printf("\n");
  for (std::size_t k = 0; k < b.prediction.classes.size(); ++k) {
    const auto& c = b.prediction.classes[k];
    const auto& cb = b.classes[k].passing;
    std::printf("%10s %10s %19s", fmt(to_mm(c.diameter)).c_str(),
                fmt(100 * c.fraction_passing, "%.2f").c_str(),
                b.has_bands ? interval(100 * cb.low, 100 * cb.high, "%.2f").c_str() : "");
    if (v) {
      const auto& vc = v->classes.at(k);
      std::printf(" %12s %19s %7s", fmt(100 * vc.simulated, "%.2f").c_str(),
                  interval(100 * vc.simulated_ci.low, 100 * vc.simulated_ci.high, "%.2f").c_str(),
                  vc.inside ? "yes" : "no");
    }
    std::printf("\n");
  }
  std::printf("search: %s; %d model evaluations, %.3f s\n", r.algorithm.c_str(), r.evaluations, r.wall_s);
  std::printf("wrote %s\n", design_path.c_str());
  if (v) {
    int inside = 0;
    for (const auto& c : v->classes) inside += c.inside;
    const std::string sim = g.target == core::GoalTarget::kD50
                                ? "d50 " + fmt(to_mm(v->simulated_target), "%.4f") + " mm"
                                : "recovery " + fmt(100 * v->simulated_target, "%.2f") + " %";
    std::printf(
        "verify: %s (t = %.4g s, steady from %.4g s): DEM %s, %s the predicted interval; %d of %zu "
        "classes inside theirs\n",
        v->run_file.c_str(), v->end_time_s, v->steady_from_s, sim.c_str(),
        v->target_inside ? "inside" : "outside", inside, v->classes.size());
  }
}

struct OptimizeFlags {
  workflows::OptimizeOptions run;
  bool json = false;
};

void optimize(const OptimizeFlags& f) {
  workflows::OptimizeOptions o = f.run;
  o.sift_executable = "/proc/self/exe";  // the --verify run is a child of this same binary
  const workflows::OptimizeOutcome out = workflows::run_optimize(o);
  if (f.json)
    std::printf("%s\n", workflows::optimize_json(out).dump(2).c_str());
  else
    print_result(out);
}

}  // namespace

void add_optimize_command(CLI::App& app) {
  auto f = std::make_shared<OptimizeFlags>();
  auto* o = &f->run;
  auto* c = app.add_subcommand(
      "optimize", "Find the aperture that meets a target by a fitted model; write it as a case file");
  c->add_option("goal", o->goal_path, "goal file (TOML): [goal] fit, case, target; [constraints]")
      ->required();
  c->add_option("-o,--output", o->output,
                "case file of the design to write (default: GOAL-design.toml here)");
  c->add_flag("--json", f->json, "print one JSON document");
  c->add_flag("--verify", o->verify,
              "run the DEM of the design (sift simulate) and compare with the prediction");
  c->add_option("--verify-end-time", o->verify_end_time,
                "simulated time of the --verify run (s; default the case's)");
  c->add_option("--threads", o->threads, "threads of the --verify run (default: sift simulate's)");
  c->callback([f] { optimize(*f); });
}

}  // namespace sift::app
