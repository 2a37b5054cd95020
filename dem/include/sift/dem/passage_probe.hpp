#pragma once
// The fidelity-2 passage probe (docs/passage-probe.md): the probability that one sphere, dropped alone onto
// the deck of a case, passes it, measured with the engine's own contact code and the attempt definition of
// the full simulation (AttemptTracker), without any particle-particle interaction.
//
// Method. Trial k is released at step round(t_k / dt), with t_k uniform over one vibration period (a
// uniform deck phase), above a uniform (x, y) over whole lattice cells of the middle 80 % of the deck (so
// the release area holds the hole pattern exactly: the geometric probability is exact in expectation).
// Release height: the lowest point `drop_height` above the deck's top face at that moment.
//
//   case approach (default): gravity tilted by the incline, g = (0, g sin(theta), -g cos(theta)), and the
//                            feed's inlet speed along -Z (the deck normal);
//   vertical:                gravity (0, 0, -g) along the deck normal, the same speed along -Z, no
//                            horizontal velocity;
//   static:                  amplitude 0 (the deck at rest), otherwise the case's vibration.
//
// Trials never interact: they run in fixed groups of consecutive releases, one engine per group without
// any pair search (EngineConfig::skip_pairs), the groups spread over `threads` threads. Each engine is
// stepped on the clock of its step count and lags its velocities half a step before the first sphere
// enters, so that a sphere's trajectory is a function of its own release alone, bit for bit: not of which
// trials share its engine, how they are grouped, or how many threads run them. Two shortcuts change no
// outcome (dem/src/passage_probe.cpp gives the arguments):
//   - free flight is not stepped in the engine: while a sphere certainly cannot touch the deck it moves
//     with constant acceleration, which velocity Verlet reproduces exactly but for rounding, so its flight
//     is computed in closed form (the probe's rules applied to it wherever they could act) and it
//     re-enters the engine one step before it could touch;
//   - vertical drops on a static deck over solid plate: gravity, velocity and every deck normal there are
//     along Z, so the sphere stays over the same point and bounces on the plate until it rests there,
//     exactly as every other sphere released over solid plate does (the same heights, speeds and contact
//     forces, bit for bit). One of them is simulated; the others take its outcome, attempts and end time.
//
// A trial ends when the sphere passes (centre below z = -t - R in the deck frame), leaves over the
// discharge end (y > L), or is stopped unresolved: after `max_attempts` failed attempts, `max_time_s`
// after its release, or (static deck) once at rest on it. Stopped and departed trials count as not
// passed.
//
// Attempt statistics as the full simulation computes them (stats/attempt_stats.hpp): each trial is one
// particle's history {attempts, passed}; a trial that left or was stopped is censored after its closed
// attempts (an attempt still open when a limit stopped it is not counted: it might yet have passed).
#include <cstdint>
#include <span>
#include <vector>

#include "sift/core/case.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/stats/attempt_stats.hpp"

namespace sift::dem {

struct PassageProbeOptions {
  std::int64_t trials = 1000;  // per diameter
  bool static_deck = false;    // amplitude 0
  bool vertical = false;       // gravity along -Z, no tilt
  std::uint64_t seed = 1;
  int threads = 1;  // worker threads, each running its own engines (results do not depend on it)
  std::int32_t max_attempts = 20;  // a trial stops after this many failed attempts
  double max_time_s = 1.0;         // ... or this long after its release
  // On a static deck only: a sphere touching the deck slower than rest_speed for rest_time is at rest
  // (on a bar, or seated in a hole) and can no longer pass: it is stopped then rather than at max_time_s.
  double rest_speed_m_s = 1e-3;
  double rest_time_s = 0.02;
  bool keep_trials = false;  // fill PassageResult::trials_detail
  // Performance only (tests compare both): with --static --vertical, simulate one sphere released over
  // solid plate and give its outcome to all the others released over solid plate (see above).
  bool share_plate_landings = true;
};

enum class TrialOutcome : std::uint8_t {
  kPassed = 0,
  kLeft = 1,        // over the discharge end
  kUnresolved = 2,  // stopped by max_attempts or max_time_s
};

/// Why an unresolved trial was stopped.
enum class TrialStop : std::uint8_t {
  kNone = 0,      // not stopped: passed or left
  kAttempts = 1,  // max_attempts failed attempts
  kTime = 2,      // max_time_s after its release
  kRest = 3,      // static deck: at rest, or provably unable to pass or to make another attempt
};

/// One trial, for tests and diagnostics.
struct PassageTrial {
  double x = 0, y = 0;        // release position in the deck plane, m
  double release_time_s = 0;  // engine time of the release (sets the deck phase)
  TrialOutcome outcome = TrialOutcome::kUnresolved;
  TrialStop stop = TrialStop::kNone;
  std::int32_t attempts = 0;  // attempts made (at passage, the successful one included)
  // Attempts with a known outcome: `attempts`, less an attempt still open when max_attempts or max_time_s
  // stopped the trial (censored: it might have passed). What the attempt statistics count.
  std::int32_t closed_attempts = 0;
  bool touched_deck = false;  // some DeckTouch at any step after the release
  double end_time_s = 0;      // engine time at which the trial ended
  double end_y = 0;           // y in the deck frame where it ended, m
};

struct PassageResult {
  double diameter = 0;  // m
  std::int64_t trials = 0;
  std::int64_t passed = 0, passed_first_attempt = 0, passed_no_contact = 0, left = 0, unresolved = 0;
  std::int64_t stopped_by_attempts = 0, stopped_by_time = 0, stopped_at_rest = 0;  // unresolved, by TrialStop
  double p_pass = 0;                                         // passed within the limits / trials
  double p_first_attempt = 0;                                // passed on its first attempt / trials
  double p_no_contact = 0;                                   // passed without any deck touch / trials
  double p_ci_low = 0, p_ci_high = 0;                        // 95 % Wilson interval of p_first_attempt
  double p_no_contact_ci_low = 0, p_no_contact_ci_high = 0;  // 95 % Wilson interval of p_no_contact
  double mean_attempts_to_pass = 0;                          // over passed trials; NaN when none passed
  double geometric_probability = 0;  // core::ScreenDesign::geometric_probability of the case's deck
  double time_step_s = 0;            // the step used

  // The full simulation's attempt statistics over the trials' histories {closed_attempts, passed}.
  std::int64_t attempts = 0;  // closed attempts of all trials
  double p_per_attempt = 0;   // passes / closed attempts (core::clustered_rate); NaN without attempts
  double p_per_attempt_ci_low = 0, p_per_attempt_ci_high = 1;  // 95 %, clustered by trial
  double p_dispersion = 1;              // clustered / binomial variance of p_per_attempt, >= 1
  std::vector<core::HazardRow> hazard;  // core::life_table rows, attempt k = 1, 2, ...
  double constant_hazard_p_value = 0;   // chi-square test of a hazard independent of k; NaN when untestable
  int constant_hazard_dof = 0;
  // Sum of attempts / sum of (end_y - y) over the trials that passed or left: the full simulation's
  // attempts per metre of deck travelled. NaN when that length is not positive, and for vertical drops on
  // a static deck (nothing drives a sphere along the deck: the length is a sum of rim kicks either way).
  double attempts_per_m = 0;

  std::vector<PassageTrial> trials_detail;  // with keep_trials, in trial order
};

/// The time step for the probe of one diameter: the case's run.time_step_s, at most the contact-resolving
/// step (TimeStepLimits::resolved) of the case's finest sphere, unless it exceeds the stability limit for
/// this (possibly smaller than any fed) diameter at the probe's impact speed, in which case the resolved
/// step for that diameter.
double passage_time_step(const core::Case& c, double diameter, const PassageProbeOptions& o);

/// Runs the probe for one diameter (m). Options out of range are core::InputErrors.
PassageResult run_passage_probe(const core::Case& c, double diameter, const PassageProbeOptions& o);

/// Each diameter with its own random stream (seeded from the seed and the diameter), so one diameter's
/// numbers do not depend on which others are asked for.
std::vector<PassageResult> run_passage_probe(const core::Case& c, std::span<const double> diameters,
                                             const PassageProbeOptions& o);

}  // namespace sift::dem
