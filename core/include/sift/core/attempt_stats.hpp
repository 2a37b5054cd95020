#pragma once
// The statistics of a run computed from its event rows (DESIGN.md §3), separated from the file reader so
// they can be checked on hand-made event sets. Every count and mass is over the steady window: events
// with time >= steady_from_s.
//
// Conventions for statistics that a class's events cannot define: an attempt statistic with nothing to
// average (no closed attempts, no passes, no particle that left) is NaN, which JSON output shows as null;
// a passing fraction of a class with no feed in the window is 0, and its fed_count of 0 says why.
#include <cstdint>
#include <span>
#include <vector>

#include "sift/core/events.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/run_file.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::core {

struct Interval {
  double low = 0, high = 0;
};

/// Wilson score interval for a binomial proportion with `successes` out of `trials`. `z` is the standard
/// normal quantile of the two-sided level (1.959963984540054 for 95 %). trials == 0 gives [0, 1].
Interval wilson_interval(std::int64_t successes, std::int64_t trials, double z = 1.959963984540054);

/// Chi-square goodness of fit of attempt numbers at passage to the geometric law P(k) = p (1-p)^(k-1),
/// k >= 1. `histogram[k-1]` counts passes at attempt k. p is estimated from the sample (maximum likelihood,
/// p = 1 / mean), so one degree of freedom is lost to it besides the total. Bins are pooled from k = 1
/// upward until each holds an expected count of at least 5; the last bin takes the whole tail (k to
/// infinity). Returns the upper-tail probability of the statistic, or NaN when fewer than one degree of
/// freedom remains (too few passes, or all at the first attempt, which is geometric with p = 1).
double geometric_law_p_value(std::span<const std::int64_t> histogram);

/// Per-class attempt statistics. `diameters` gives the classes (m); events of another class are an
/// InputError (a damaged run file).
std::vector<AttemptClassStats> compute_attempt_stats(std::span<const double> diameters,
                                                     std::span<const AttemptEvent> attempts,
                                                     std::span<const OutflowEvent> outflow,
                                                     std::span<const FeedEvent> feed, double steady_from_s);

/// Passings per class over the steady window, with the along-deck distribution over `segments` equal
/// segments of [0, design.length] (by the y where the particle passed, clamped into the deck).
PassingResult compute_passing(const ScreenDesign& design, std::span<const double> diameters,
                              std::span<const OutflowEvent> outflow, std::span<const FeedEvent> feed,
                              double steady_from_s, int segments);

/// Sum over classes of |fed - undersize - oversize - on deck| mass, kg.
double mass_balance_error_kg(std::span<const ClassSummary> summary);

}  // namespace sift::core
