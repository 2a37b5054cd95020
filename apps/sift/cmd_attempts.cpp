// sift attempts RUN.h5: the microscopic attempt statistics and the passings of one DEM run, per size class.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.hpp"
#include "json_out.hpp"
#include "sift/core/units.hpp"
#include "sift/io/run_file.hpp"

namespace sift::app {
namespace {

struct AttemptsOptions {
  std::string run_file;
  bool json = false;
  std::optional<double> steady_from;
};

// Prints "-" for an undefined statistic rather than "nan", which reads like a bug.
std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

void print_table(const std::string& path, const core::RunData& r) {
  std::printf("%s: steady window %s .. %s s, seed %llu\n", path.c_str(),
              fmt(r.config.run.steady_from_s).c_str(), fmt(r.end_time_s).c_str(),
              static_cast<unsigned long long>(r.seed));
  // A run its stop rule ended: the window ends at the stop, not at the case's end time.
  if (r.stopped_by_rule)
    std::printf("stopped by run.stop_when_ci_pp = %s pp at t = %s s (case end time %s s)\n",
                fmt(r.config.run.stop.ci_half_width_pp).c_str(), fmt(r.stop_time_s).c_str(),
                fmt(r.config.run.end_time_s).c_str());
  std::printf("%8s %8s %8s %9s %9s %8s %19s %8s %9s %9s %9s\n", "d_mm", "fed", "passed", "%passing",
              "attempts", "p", "p 95% CI", "k_mean", "geom_pv", "att/m", "t_res_s");
  for (std::size_t k = 0; k < r.passing.classes.size(); ++k) {
    const auto& p = r.passing.classes[k];
    const auto& a = r.attempts.at(k);
    const std::string ci = "[" + fmt(a.p_ci_low) + ", " + fmt(a.p_ci_high) + "]";
    std::printf("%8s %8.0f %8.0f %9s %9lld %8s %19s %8s %9s %9s %9s\n",
                fmt(core::units::to_mm(p.diameter)).c_str(), p.fed_count, p.passed_count,
                fmt(100.0 * p.fraction_passing, "%.2f").c_str(), static_cast<long long>(a.attempts),
                fmt(a.p_single_attempt).c_str(), ci.c_str(), fmt(a.mean_attempts_to_pass).c_str(),
                fmt(a.geometric_law_p_value, "%.3f").c_str(), fmt(a.attempts_per_m).c_str(),
                fmt(a.mean_residence_time_s).c_str());
  }
  const double seg = r.config.design.length / r.config.run.segments;
  std::printf("\nalong the deck: passed fraction of the class's feed per %s mm segment\n",
              fmt(core::units::to_mm(seg)).c_str());
  for (const auto& p : r.passing.classes) {
    std::printf("%8s ", fmt(core::units::to_mm(p.diameter)).c_str());
    for (double f : p.along_deck_fraction) std::printf(" %6.4f", f);
    std::printf("\n");
  }
  std::printf("\nmass balance error (fed - undersize - oversize - on deck): %s kg\n",
              std::isfinite(r.mass_balance_error_kg) ? fmt(r.mass_balance_error_kg, "%.3g").c_str()
                                                     : "unknown (no /summary)");
}

void run_attempts(const AttemptsOptions& o) {
  const core::RunData r = core::read_run(o.run_file, o.steady_from);
  if (o.json) {
    nlohmann::json j = run_json(r);
    j["run_file"] = o.run_file;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  print_table(o.run_file, r);
}

}  // namespace

void add_attempts_command(CLI::App& app) {
  auto o = std::make_shared<AttemptsOptions>();
  auto* c = app.add_subcommand("attempts", "Attempt statistics and passings per size class of a DEM run");
  c->add_option("run_file", o->run_file, "run file written by sift simulate (RUN.h5)")->required();
  c->add_flag("--json", o->json, "print one JSON document");
  c->add_option("--steady-from", o->steady_from,
                "start of the steady window, s (default: the run's run.steady_from_s)");
  c->callback([o] { run_attempts(*o); });
}

}  // namespace sift::app
