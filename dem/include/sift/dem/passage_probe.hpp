#pragma once
// The fidelity-2 passage probe (DESIGN.md §3, §9): the probability that one sphere, dropped alone onto the
// deck of a case, passes it, measured with the engine's own contact code and the attempt definition of
// the full simulation (AttemptTracker), without any particle-particle interaction.
//
// Method. All trials of one diameter run in one Engine whose particle-particle law is identically zero
// (zero modulus, friction and damping: every pair term is exactly +0), so the spheres fly through each
// other and each one's trajectory is bit-for-bit the trajectory it would have alone, whatever the other
// trials and the thread count. Trial k is released at step round(t_k / dt), with t_k uniform over one
// vibration period (a uniform deck phase), above a uniform (x, y) over whole lattice cells of the middle
// 80 % of the deck (so the release area holds the hole pattern exactly: the geometric probability is
// exact in expectation). Release height: the lowest point `drop_height` above the deck's top face at that
// moment.
//
//   case approach (default): gravity tilted by the incline, g = (0, g sin(theta), -g cos(theta)), and the
//                            feed's inlet speed along -Z (the deck normal);
//   vertical:                gravity (0, 0, -g) along the deck normal, the same speed along -Z, no
//                            horizontal velocity;
//   static:                  amplitude 0 (the deck at rest), otherwise the case's vibration.
//
// A trial ends when the sphere passes (centre below z = -t - R in the deck frame), leaves over the
// discharge end (y > L), or is stopped unresolved: after `max_attempts` failed attempts, `max_time_s`
// after its release, or (static deck) once at rest on it. Stopped and departed trials count as not
// passed.
#include <cstdint>
#include <span>
#include <vector>

#include "sift/core/case.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::dem {

struct PassageProbeOptions {
  std::int64_t trials = 1000;  // per diameter
  bool static_deck = false;    // amplitude 0
  bool vertical = false;       // gravity along -Z, no tilt
  std::uint64_t seed = 1;
  int threads = 1;                 // engine threads (results do not depend on it)
  std::int32_t max_attempts = 20;  // a trial stops after this many failed attempts
  double max_time_s = 1.0;         // ... or this long after its release
  // On a static deck only: a sphere touching the deck slower than rest_speed for rest_time is at rest
  // (on a bar, or seated in a hole) and can no longer pass: it is stopped then rather than at max_time_s.
  double rest_speed_m_s = 1e-3;
  double rest_time_s = 0.02;
  bool keep_trials = false;  // fill PassageResult::trials_detail
};

enum class TrialOutcome : std::uint8_t {
  kPassed = 0,
  kLeft = 1,        // over the discharge end
  kUnresolved = 2,  // stopped by max_attempts or max_time_s
};

/// One trial, for tests and diagnostics.
struct PassageTrial {
  double x = 0, y = 0;        // release position in the deck plane, m
  double release_time_s = 0;  // engine time of the release (sets the deck phase)
  TrialOutcome outcome = TrialOutcome::kUnresolved;
  std::int32_t attempts = 0;  // attempts made (at passage, the successful one included)
  bool touched_deck = false;  // some DeckTouch at any step after the release
};

struct PassageResult {
  double diameter = 0;  // m
  std::int64_t trials = 0;
  std::int64_t passed = 0, passed_first_attempt = 0, passed_no_contact = 0, left = 0, unresolved = 0;
  double p_pass = 0;                                         // passed within the limits / trials
  double p_first_attempt = 0;                                // passed on its first attempt / trials
  double p_no_contact = 0;                                   // passed without any deck touch / trials
  double p_ci_low = 0, p_ci_high = 0;                        // 95 % Wilson interval of p_first_attempt
  double p_no_contact_ci_low = 0, p_no_contact_ci_high = 0;  // 95 % Wilson interval of p_no_contact
  double mean_attempts_to_pass = 0;                          // over passed trials; NaN when none passed
  double geometric_probability = 0;         // geometric_passage_probability() of the case's deck
  double time_step_s = 0;                   // the step used
  std::vector<PassageTrial> trials_detail;  // with keep_trials, in trial order
};

/// (a_x - d)(a_y - d) / ((a_x + b_x)(a_y + b_y)) for d < min(a_x, a_y), else 0: the chance that the
/// centre of a sphere falling straight down at a uniform position clears every rim.
double geometric_passage_probability(const core::ScreenDesign& design, double diameter);

/// The time step for the probe of one diameter: the case's run.time_step_s, unless it exceeds the
/// stability limit for this (possibly smaller than any fed) diameter at the probe's impact speed, in
/// which case the recommended step for that diameter.
double passage_time_step(const core::Case& c, double diameter, const PassageProbeOptions& o);

/// Runs the probe for one diameter (m). Options out of range are core::InputErrors.
PassageResult run_passage_probe(const core::Case& c, double diameter, const PassageProbeOptions& o);

/// Each diameter with its own random stream (seeded from the seed and the diameter), so one diameter's
/// numbers do not depend on which others are asked for.
std::vector<PassageResult> run_passage_probe(const core::Case& c, std::span<const double> diameters,
                                             const PassageProbeOptions& o);

}  // namespace sift::dem
