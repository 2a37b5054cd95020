// sift passage CASE.toml --diameters-mm LIST: the fidelity-2 passage probe (single spheres dropped onto the
// case's deck, simulated with the engine's contact code; see docs/passage-probe.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "sift/core/cpu.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/passage_probe.hpp"
#include "sift/io/case.hpp"

namespace sift::app {
namespace {

struct PassageOptions {
  std::string case_file;
  std::vector<double> diameters_mm;
  std::int64_t trials = 1000;
  std::int64_t seed = -1;  // -1: the case's run.seed
  int threads = 0;         // 0: one per idle core
  std::int64_t max_attempts = 20;
  double max_time_s = 1.0;
  bool static_deck = false, vertical = false, json = false;
};

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

void check(bool ok, const std::string& flag, const std::string& value, const std::string& allowed) {
  if (!ok) throw core::InputError(flag, value, allowed);
}

// Undefined statistics (no passes) are NaN inside; JSON has no NaN, so they print as null.
nlohmann::json number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

void run_passage(const PassageOptions& o) {
  check(!o.diameters_mm.empty(), "--diameters-mm", "(none)", "one or more diameters in (0, 1000] mm");
  for (double d : o.diameters_mm) check(d > 0 && d <= 1000, "--diameters-mm", num(d), "(0, 1000] mm");
  check(o.trials >= 1 && o.trials <= 100'000'000, "--trials", std::to_string(o.trials), "1..100000000");
  check(o.seed >= -1, "--seed", std::to_string(o.seed), ">= 0");
  check(o.threads >= 0 && o.threads <= 1024, "--threads", std::to_string(o.threads),
        "1..1024 (0 or none: every hardware thread)");
  check(o.max_attempts >= 1 && o.max_attempts <= 1'000'000, "--max-attempts", std::to_string(o.max_attempts),
        "1..1000000");
  check(o.max_time_s > 0 && o.max_time_s <= 1000, "--max-time-s", num(o.max_time_s), "(0, 1000] s");

  const core::Case c = core::load_case(o.case_file);
  dem::PassageProbeOptions p;
  p.trials = o.trials;
  p.static_deck = o.static_deck;
  p.vertical = o.vertical;
  p.seed = o.seed >= 0 ? static_cast<std::uint64_t>(o.seed) : c.run.seed;
  p.threads = o.threads > 0 ? o.threads : core::default_threads();
  p.max_attempts = static_cast<std::int32_t>(o.max_attempts);
  p.max_time_s = o.max_time_s;

  std::vector<double> diameters;
  for (double d : o.diameters_mm) diameters.push_back(core::units::from_mm(d));
  std::vector<dem::PassageResult> results;
  for (double d : diameters) {
    std::fprintf(stderr, "passage: d = %s mm, %lld trials\n", num(core::units::to_mm(d)).c_str(),
                 static_cast<long long>(p.trials));
    results.push_back(dem::run_passage_probe(c, d, p));
  }

  if (o.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& r : results) {
      nlohmann::json hazard = nlohmann::json::array();
      for (const auto& h : r.hazard)
        hazard.push_back({{"attempt", h.attempt},
                          {"at_risk", h.at_risk},
                          {"passes", h.passes},
                          {"hazard", number(h.hazard)},
                          {"ci_low", h.ci_low},
                          {"ci_high", h.ci_high}});
      list.push_back({
          {"diameter_mm", core::units::to_mm(r.diameter)},
          {"trials", r.trials},
          {"passed", r.passed},
          {"left", r.left},
          {"unresolved", r.unresolved},
          {"p_pass", r.p_pass},
          {"p_first_attempt", r.p_first_attempt},
          {"p_no_contact", r.p_no_contact},
          {"p_ci_low", r.p_ci_low},
          {"p_ci_high", r.p_ci_high},
          {"p_no_contact_ci_low", r.p_no_contact_ci_low},
          {"p_no_contact_ci_high", r.p_no_contact_ci_high},
          {"mean_attempts_to_pass", number(r.mean_attempts_to_pass)},
          {"geometric_probability", r.geometric_probability},
          {"time_step_s", r.time_step_s},
          {"stopped_by_attempts", r.stopped_by_attempts},
          {"stopped_by_time", r.stopped_by_time},
          {"stopped_at_rest", r.stopped_at_rest},
          {"attempts", r.attempts},
          {"p_per_attempt", number(r.p_per_attempt)},
          {"p_per_attempt_ci_low", r.p_per_attempt_ci_low},
          {"p_per_attempt_ci_high", r.p_per_attempt_ci_high},
          {"p_dispersion", r.p_dispersion},
          {"hazard", hazard},
          {"constant_hazard_p_value", number(r.constant_hazard_p_value)},
          {"constant_hazard_dof", r.constant_hazard_dof},
          {"attempts_per_m", number(r.attempts_per_m)},
      });
    }
    const nlohmann::json j = {
        {"case_file", o.case_file},       {"case_toml", c.source_text}, {"design", c.design.name},
        {"static", o.static_deck},        {"vertical", o.vertical},     {"seed", p.seed},
        {"max_attempts", p.max_attempts}, {"max_time_s", p.max_time_s}, {"results", list}};
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s: %s deck, %s approach, seed %llu, stop after %d failed attempts or %s s\n",
              o.case_file.c_str(), o.static_deck ? "static" : "vibrating", o.vertical ? "vertical" : "case",
              static_cast<unsigned long long>(p.seed), p.max_attempts, num(p.max_time_s).c_str());
  std::printf("%8s %8s %9s %21s %9s %21s %9s %21s %8s %9s %8s\n", "d_mm", "trials", "p_first",
              "p_first 95% CI", "p_nocont", "p_nocont 95% CI", "p_attempt", "p_attempt 95% CI", "k_mean",
              "p_geom", "p_pass");
  for (const auto& r : results) {
    char ci[64], cn[64], pa[32], ca[64], k[32];
    std::snprintf(ci, sizeof ci, "[%.4f, %.4f]", r.p_ci_low, r.p_ci_high);
    std::snprintf(cn, sizeof cn, "[%.4f, %.4f]", r.p_no_contact_ci_low, r.p_no_contact_ci_high);
    if (std::isfinite(r.p_per_attempt)) {
      std::snprintf(pa, sizeof pa, "%.4f", r.p_per_attempt);
      std::snprintf(ca, sizeof ca, "[%.4f, %.4f]", r.p_per_attempt_ci_low, r.p_per_attempt_ci_high);
    } else {
      std::snprintf(pa, sizeof pa, "-");
      std::snprintf(ca, sizeof ca, "-");
    }
    if (std::isfinite(r.mean_attempts_to_pass))
      std::snprintf(k, sizeof k, "%.3f", r.mean_attempts_to_pass);
    else
      std::snprintf(k, sizeof k, "-");
    std::printf("%8.4g %8lld %9.4f %21s %9.4f %21s %9s %21s %8s %9.4f %8.4f\n",
                core::units::to_mm(r.diameter), static_cast<long long>(r.trials), r.p_first_attempt, ci,
                r.p_no_contact, cn, pa, ca, k, r.geometric_probability, r.p_pass);
  }
}

}  // namespace

void add_passage_command(CLI::App& app) {
  auto o = std::make_shared<PassageOptions>();
  auto* c = app.add_subcommand("passage", "Passage probe: single spheres dropped onto the case's deck");
  c->add_option("case_file", o->case_file,
                "case file (DESIGN.toml): design, material, deck contact, feed, run")
      ->required();
  c->add_option("--diameters-mm", o->diameters_mm, "sphere diameters, comma separated (mm)")
      ->required()
      ->delimiter(',');
  c->add_option("--trials", o->trials, "trials per diameter (default 1000)");
  c->add_flag("--static", o->static_deck, "deck at rest (amplitude 0)");
  c->add_flag("--vertical", o->vertical, "gravity along the deck normal, no incline");
  c->add_option("--seed", o->seed, "random seed (default: the case's run.seed)");
  c->add_option("--threads", o->threads,
                "threads running the trials (default: one per idle core; results do not depend on it)");
  c->add_option("--max-attempts", o->max_attempts,
                "stop a trial after this many failed attempts (default 20)");
  c->add_option("--max-time-s", o->max_time_s, "stop a trial this long after its release (default 1 s)");
  c->add_flag("--json", o->json, "print one JSON document");
  c->callback([o] { run_passage(*o); });
}

}  // namespace sift::app
