#include "sift/dem/stop_rule.hpp"

#include <algorithm>
#include <cmath>

#include "sift/stats/attempt_stats.hpp"

namespace sift::dem {

StopVerdict stop_verdict(const core::RunData& run) {
  const core::RunControl& rc = run.config.run;
  StopVerdict v;
  v.in_window = run.end_time_s > rc.steady_from_s;
  const core::WindowChecks w = core::check_window(run);
  v.steady = w.steady;
  v.outflow_to_feed = w.outflow_to_feed;
  const double a_min = std::min(run.config.design.aperture_x, run.config.design.aperture_y);
  bool all_narrow = true;
  for (const auto& c : run.passing.classes) {
    if (!(c.diameter < a_min)) continue;  // cannot pass: 0 % by geometry, nothing to estimate
    ++v.passable_classes;
    // As run_json() writes percent_passing_ci_low/high. A class with no leaving particle has [0, 1]: a
    // half-width of 50 pp, never below a target in (0, 50], so it keeps the run going.
    const core::Interval ci =
        core::dispersed_wilson_interval(c.fraction_passing, core::binomial_trials(c), c.dispersion);
    const double half_pp = 100.0 * (ci.high - ci.low) / 2;
    if (!(half_pp <= v.widest_half_width_pp)) {  // NaN compares false: the first class sets it
      v.widest_half_width_pp = half_pp;
      v.widest_diameter = c.diameter;
    }
    if (!(half_pp < rc.stop.ci_half_width_pp)) all_narrow = false;
  }
  v.stop = rc.stop.on() && v.in_window && v.steady && all_narrow;
  return v;
}

StopWindow::StopWindow(const core::Case& c) {
  run_.config = c;
  run_.seed = c.run.seed;
  run_.time_step_s = c.run.time_step_s;
}

void StopWindow::add(std::span<const core::FeedEvent> feed, std::span<const core::OutflowEvent> outflow) {
  const double from = run_.config.run.steady_from_s;
  for (const auto& e : feed)
    if (e.time_s >= from) feed_.push_back(e);
  for (const auto& e : outflow)
    if (e.time_s >= from) outflow_.push_back(e);
}

StopVerdict StopWindow::check(double time_s) const {
  core::RunData r = run_;
  r.end_time_s = time_s;
  const core::RunControl& rc = r.config.run;
  r.passing = core::compute_passing(r.config.design, r.config.feed.diameters(), outflow_, feed_,
                                    rc.steady_from_s, rc.segments);
  return stop_verdict(r);
}

}  // namespace sift::dem
