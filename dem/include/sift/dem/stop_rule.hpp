#pragma once
// The stop rule of a run (run.stop_when_ci_pp; docs/physics.md, "Stopping when the answer is known"). At a
// checkpoint inside the steady window, the run ends when every passable class's 95 % interval of % passing
// (the one `sift attempts` prints: Wilson's, widened by the passing's dispersion over time blocks) has a
// half-width below the target, and the outflow over the window so far is within 5 % of the feed
// (core::check_window). Computed with those same functions on the events the run has written, so that
// the stopped run's file shows the intervals that stopped it.
#include <limits>
#include <span>
#include <vector>

#include "sift/core/case.hpp"
#include "sift/core/events.hpp"
#include "sift/core/run_data.hpp"

namespace sift::dem {

/// What the rule found at one checkpoint.
struct StopVerdict {
  bool stop = false;
  bool in_window = false;  // the time is past run.steady_from_s
  bool steady = false;     // outflow within 5 % of the case's feed rate over the window so far
  double outflow_to_feed = std::numeric_limits<double>::quiet_NaN();
  int passable_classes = 0;  // diameter below min(aperture_x, aperture_y)
  // The widest 95 % half-width of % passing among the passable classes (percentage points; NaN without a
  // passable class) and the diameter of its class (m).
  double widest_half_width_pp = std::numeric_limits<double>::quiet_NaN();
  double widest_diameter = 0;
};

/// The rule on a run's statistics as read back (RunData: passing over the window up to end_time_s): the
/// test the run applied at its checkpoints. `stop` is false while the case's rule is off.
StopVerdict stop_verdict(const core::RunData& run);

/// The events of the steady window so far, as a run flushes them to its file, and the rule on them. Kept in
/// memory so that the check at each checkpoint reads no file: one pass over the window's outflow.
class StopWindow {
 public:
  explicit StopWindow(const core::Case& c);
  /// Events written to the run file (in order); those before run.steady_from_s are dropped.
  void add(std::span<const core::FeedEvent> feed, std::span<const core::OutflowEvent> outflow);
  /// The rule with the window ending at `time_s` (the checkpoint's time).
  StopVerdict check(double time_s) const;

 private:
  core::RunData run_;  // config, time step and seed only: check() fills the rest in a copy
  std::vector<core::FeedEvent> feed_;
  std::vector<core::OutflowEvent> outflow_;
};

}  // namespace sift::dem
