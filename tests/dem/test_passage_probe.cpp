// The fidelity-2 passage probe: vertical drops on a static deck against the geometric (Gaudin) law, spheres
// larger than the aperture, reproducibility, and the bookkeeping of its counts.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sift/core/case.hpp"
#include "sift/core/errors.hpp"
#include "sift/dem/passage_probe.hpp"

namespace {

using namespace sift::dem;
using sift::core::Case;

constexpr double kMm = 1e-3;

/// The reference base deck (3.5 mm square holes, 3.0 mm bars, 1 mm plate, 65 mm wide, 600 mm long, 15 deg,
/// 1 mm at 20 Hz normal to the deck) with glass-like soft spheres. A 2 mm drop keeps the tests short; the
/// probe is otherwise exactly what `sift passage` runs.
Case base_case() {
  Case c;
  c.material.density_kg_m3 = 2500;
  c.material.young_pa = 1e7;
  c.material.poisson = 0.29;
  c.material.surface = {0.3, 0.002, 1e-5};
  c.deck_surface = {0.3, 0.002, 1e-5};
  c.feed.drop_height = 2.0 * kMm;
  c.feed.inlet_speed_m_s = 0.1;
  c.run.time_step_s = 0.0;  // the recommended step per diameter
  return c;
}

PassageProbeOptions static_vertical(std::int64_t trials) {
  PassageProbeOptions o;
  o.trials = trials;
  o.static_deck = true;
  o.vertical = true;
  o.seed = 2;
  // A sphere that misses the window hits a rim or a bar within ~20 ms of this drop; stopping it after its
  // first failed attempt, or 40 ms, cannot change whether it passed without contact.
  o.max_attempts = 1;
  o.max_time_s = 0.04;
  o.keep_trials = true;
  return o;
}

/// Whether (x, y) lies in the window of some hole shrunk by the sphere's radius on every side: a sphere
/// falling straight down there never touches the deck.
bool in_window(const sift::core::ScreenDesign& d, double x, double y, double diameter) {
  const double u = std::fmod(x, d.pitch_x()) - 0.5 * d.bar_x;
  const double v = std::fmod(y, d.pitch_y()) - 0.5 * d.bar_y;
  const double r = 0.5 * diameter;
  return u > r && u < d.aperture_x - r && v > r && v < d.aperture_y - r;
}

TEST(PassageProbe, GeometricProbabilityClosedForm) {
  sift::core::ScreenDesign d;  // 3.5 x 3.5 mm holes, 3.0 mm bars
  EXPECT_NEAR(d.geometric_probability(1.0 * kMm), 2.5 * 2.5 / (6.5 * 6.5), 1e-15);
  EXPECT_NEAR(d.geometric_probability(3.0 * kMm), 0.5 * 0.5 / (6.5 * 6.5), 1e-15);
  EXPECT_EQ(d.geometric_probability(3.5 * kMm), 0.0);
  EXPECT_EQ(d.geometric_probability(5.0 * kMm), 0.0);
  d.aperture_y = 7.0 * kMm;  // a slot: the shorter side decides
  EXPECT_NEAR(d.geometric_probability(2.0 * kMm), 1.5 * 5.0 / (6.5 * 10.0), 1e-15);
  EXPECT_EQ(d.geometric_probability(3.6 * kMm), 0.0);
}

// Vertical drops on a static deck: a sphere passes without touching exactly when its release point lies in
// a hole's window shrunk by R (checked trial by trial: this is deterministic geometry, no statistics), so
// p_no_contact estimates the Gaudin probability (a - d)^2 / p^2 and its 95 % Wilson interval must hold it.
// 1500 trials give a half-width of 0.6-1.8 percentage points. (Seed 1 happens to draw 2.1 sigma few
// release points in the 1 mm windows: the per-trial check is what makes the agreement more than luck.)
TEST(PassageProbe, StaticVerticalNoContactPassageIsGeometric) {
  const Case c = base_case();
  for (double d_mm : {1.0, 2.0, 3.0}) {
    const double d = d_mm * kMm;
    const PassageResult r = run_passage_probe(c, d, static_vertical(1500));
    ASSERT_EQ(r.trials_detail.size(), 1500u);
    std::int64_t inside = 0;
    for (const PassageTrial& t : r.trials_detail) {
      const bool clean = t.outcome == TrialOutcome::kPassed && !t.touched_deck;
      const bool in = in_window(c.design, t.x, t.y, d);
      inside += in;
      EXPECT_EQ(clean, in) << "d = " << d_mm << " mm, release at (" << t.x << ", " << t.y << ")";
      // A clean pass is one attempt: the tracker opens it at the top plane and it ends as the pass.
      if (clean) {
        EXPECT_EQ(t.attempts, 1);
      }
    }
    EXPECT_EQ(r.passed_no_contact, inside);
    EXPECT_NEAR(r.geometric_probability, (3.5 - d_mm) * (3.5 - d_mm) / (6.5 * 6.5), 1e-12);
    EXPECT_LE(r.p_no_contact_ci_low, r.geometric_probability) << "d = " << d_mm << " mm";
    EXPECT_GE(r.p_no_contact_ci_high, r.geometric_probability) << "d = " << d_mm << " mm";
    // Rim hits that still fall in on the first attempt only add to the clean passes.
    EXPECT_GE(r.p_first_attempt, r.p_no_contact);
    EXPECT_LE(r.p_ci_low, r.p_first_attempt);
    EXPECT_GE(r.p_ci_high, r.p_first_attempt);
  }
}

// d >= min(a) never passes a static deck: it comes to rest on the bars or seated on the four rims.
TEST(PassageProbe, SpheresLargerThanTheApertureNeverPass) {
  const Case c = base_case();
  for (double d_mm : {3.6, 4.5}) {
    PassageProbeOptions o = static_vertical(300);
    o.max_attempts = 20;
    const PassageResult r = run_passage_probe(c, d_mm * kMm, o);
    EXPECT_EQ(r.passed, 0) << "d = " << d_mm << " mm";
    EXPECT_EQ(r.p_first_attempt, 0.0);
    EXPECT_EQ(r.p_no_contact, 0.0);
    EXPECT_TRUE(std::isnan(r.mean_attempts_to_pass));
    EXPECT_EQ(r.geometric_probability, 0.0);
    EXPECT_EQ(r.unresolved, r.trials);  // all stopped by the limits, none left the deck
  }
}

bool same_or_nan(double a, double b) {
  return a == b || (std::isnan(a) && std::isnan(b));
}

void expect_same(const PassageResult& a, const PassageResult& b) {
  EXPECT_EQ(a.passed, b.passed);
  EXPECT_EQ(a.passed_first_attempt, b.passed_first_attempt);
  EXPECT_EQ(a.passed_no_contact, b.passed_no_contact);
  EXPECT_EQ(a.left, b.left);
  EXPECT_EQ(a.unresolved, b.unresolved);
  EXPECT_EQ(a.p_first_attempt, b.p_first_attempt);
  EXPECT_EQ(a.p_no_contact, b.p_no_contact);
  EXPECT_TRUE(same_or_nan(a.mean_attempts_to_pass, b.mean_attempts_to_pass));
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_TRUE(same_or_nan(a.p_per_attempt, b.p_per_attempt));
  EXPECT_EQ(a.p_per_attempt_ci_low, b.p_per_attempt_ci_low);
  EXPECT_EQ(a.p_per_attempt_ci_high, b.p_per_attempt_ci_high);
  EXPECT_TRUE(same_or_nan(a.attempts_per_m, b.attempts_per_m));
  EXPECT_EQ(a.hazard.size(), b.hazard.size());
  ASSERT_EQ(a.trials_detail.size(), b.trials_detail.size());
  for (std::size_t k = 0; k < a.trials_detail.size(); ++k) {
    const PassageTrial &s = a.trials_detail[k], &t = b.trials_detail[k];
    EXPECT_EQ(s.x, t.x);
    EXPECT_EQ(s.y, t.y);
    EXPECT_EQ(s.release_time_s, t.release_time_s);
    EXPECT_EQ(s.outcome, t.outcome) << "trial " << k;
    EXPECT_EQ(s.stop, t.stop) << "trial " << k;
    EXPECT_EQ(s.attempts, t.attempts) << "trial " << k;
    EXPECT_EQ(s.closed_attempts, t.closed_attempts) << "trial " << k;
    EXPECT_EQ(s.touched_deck, t.touched_deck) << "trial " << k;
    EXPECT_EQ(s.end_time_s, t.end_time_s) << "trial " << k;
    EXPECT_EQ(s.end_y, t.end_y) << "trial " << k;
  }
}

// The case approach on the vibrating deck: the same seed gives the same numbers, trial by trial. Another
// seed gives other trials.
TEST(PassageProbe, ReproducibleForASeed) {
  const Case c = base_case();
  PassageProbeOptions o;
  o.trials = 120;
  o.seed = 42;
  o.max_attempts = 5;
  o.max_time_s = 0.15;
  o.keep_trials = true;
  const PassageResult a = run_passage_probe(c, 2.0 * kMm, o);
  const PassageResult b = run_passage_probe(c, 2.0 * kMm, o);
  expect_same(a, b);

  // Bookkeeping: every trial ends one way; release phases cover one 20 Hz period.
  EXPECT_EQ(a.passed + a.left + a.unresolved, a.trials);
  EXPECT_LE(a.passed_first_attempt, a.passed);
  EXPECT_LE(a.passed_no_contact, a.passed_first_attempt);
  EXPECT_GT(a.passed, 0);
  EXPECT_GE(a.mean_attempts_to_pass, 1.0);
  double latest = 0;
  for (const PassageTrial& t : a.trials_detail) {
    EXPECT_GE(t.release_time_s, 0.0);
    latest = std::max(latest, t.release_time_s);
    EXPECT_GT(t.attempts, 0);  // every trial reached the deck
    EXPECT_LE(t.attempts, o.max_attempts + 1);
  }
  EXPECT_GT(latest, 0.04);  // phases spread over the 50 ms period, not all at t = 0
  EXPECT_LE(latest, 0.05 + a.time_step_s);

  o.seed = 43;
  const PassageResult other = run_passage_probe(c, 2.0 * kMm, o);
  EXPECT_NE(other.trials_detail[0].x, a.trials_detail[0].x);
}

// Trials run in fixed groups of 256, one engine each, spread over the threads: 1, 2 and 3 threads give the
// same trials bit for bit, on the vibrating deck with the case approach and on the static deck with
// vertical drops. 600 trials make three groups (kept short: 60 ms each, as an oversubscribed test machine
// makes threads slow).
TEST(PassageProbe, ResultsDoNotDependOnTheThreadCount) {
  const Case c = base_case();
  for (bool fixed : {false, true}) {
    PassageProbeOptions o = fixed ? static_vertical(600) : PassageProbeOptions{};
    o.trials = 600;
    o.share_plate_landings = false;  // all 600 simulated, in three groups
    o.seed = 7;
    o.max_attempts = 5;
    o.max_time_s = 0.06;
    o.keep_trials = true;
    o.threads = 1;
    const PassageResult one = run_passage_probe(c, 2.0 * kMm, o);
    EXPECT_GT(one.passed, 0);
    for (int threads : {2, 3}) {
      o.threads = threads;
      SCOPED_TRACE(std::string(fixed ? "static vertical" : "vibrating case approach") + ", " +
                   std::to_string(threads) + " threads");
      expect_same(one, run_passage_probe(c, 2.0 * kMm, o));
    }
  }
}

// With --static --vertical the spheres released over solid plate share one simulated landing; simulating
// each of them gives the same trials bit for bit.
TEST(PassageProbe, SharedPlateLandingsAreTheSimulatedOnes) {
  const Case c = base_case();
  PassageProbeOptions o = static_vertical(300);
  o.max_attempts = 20;
  o.max_time_s = 0.3;
  const PassageResult shared = run_passage_probe(c, 2.0 * kMm, o);
  o.share_plate_landings = false;
  const PassageResult each = run_passage_probe(c, 2.0 * kMm, o);
  expect_same(shared, each);
  // Most of the plate is solid: most trials land on it and bounce there (attempts that fail) until a limit.
  EXPECT_GT(shared.unresolved, shared.trials / 2);
}

// The full simulation's attempt statistics, on the trials' histories {closed attempts, passed}.
TEST(PassageProbe, AttemptStatisticsAreThoseOfTheTrials) {
  const Case c = base_case();
  for (double d_mm : {1.0, 2.0, 3.0}) {
    SCOPED_TRACE("d = " + std::to_string(d_mm) + " mm");
    PassageProbeOptions o = static_vertical(1500);
    o.max_attempts = 20;
    o.max_time_s = 0.3;
    const PassageResult r = run_passage_probe(c, d_mm * kMm, o);
    std::int64_t attempts = 0, passes = 0;
    for (const PassageTrial& t : r.trials_detail) {
      attempts += t.closed_attempts;
      passes += t.outcome == TrialOutcome::kPassed;
      EXPECT_LE(t.closed_attempts, t.attempts);
      EXPECT_GE(t.closed_attempts, t.attempts - 1);
      // Only an attempt cut by a limit is left out, and never the passing one.
      if (t.closed_attempts < t.attempts) {
        EXPECT_EQ(t.outcome, TrialOutcome::kUnresolved);
        EXPECT_TRUE(t.stop == TrialStop::kAttempts || t.stop == TrialStop::kTime);
      }
      if (t.stop == TrialStop::kAttempts) {
        EXPECT_EQ(t.closed_attempts, o.max_attempts);
      }
    }
    EXPECT_EQ(r.attempts, attempts);
    EXPECT_EQ(r.passed, passes);
    EXPECT_EQ(r.stopped_by_attempts + r.stopped_by_time + r.stopped_at_rest, r.unresolved);
    // p per attempt: passes / closed attempts, inside its (clustered) interval, at most 1.
    ASSERT_GT(attempts, 0);
    EXPECT_DOUBLE_EQ(r.p_per_attempt, static_cast<double>(passes) / static_cast<double>(attempts));
    EXPECT_LE(r.p_per_attempt, 1.0);
    EXPECT_LE(r.p_per_attempt_ci_low, r.p_per_attempt);
    EXPECT_GE(r.p_per_attempt_ci_high, r.p_per_attempt);
    EXPECT_GE(r.p_dispersion, 1.0);
    // The life table: every trial reaches the deck, so all are at risk at attempt 1, and the passes at
    // attempt 1 are the first-attempt passes. The hazard there is at least the geometric probability: every
    // clean pass is a first-attempt pass, and rim hits that still fall in add to them.
    ASSERT_FALSE(r.hazard.empty());
    EXPECT_EQ(r.hazard[0].attempt, 1);
    EXPECT_EQ(r.hazard[0].at_risk, r.trials);
    EXPECT_EQ(r.hazard[0].passes, r.passed_first_attempt);
    EXPECT_DOUBLE_EQ(r.hazard[0].hazard, r.p_first_attempt);
    EXPECT_GE(r.hazard[0].ci_high, r.geometric_probability);
    EXPECT_GE(r.hazard[0].passes, r.passed_no_contact);
    std::int64_t row_passes = 0;
    for (std::size_t k = 0; k < r.hazard.size(); ++k) {
      EXPECT_EQ(r.hazard[k].attempt, static_cast<std::int32_t>(k + 1));
      if (k > 0) {
        EXPECT_LE(r.hazard[k].at_risk, r.hazard[k - 1].at_risk);
      }
      EXPECT_LE(r.hazard[k].ci_low, r.hazard[k].hazard + 1e-12);  // Wilson's bound at 0 passes rounds
      EXPECT_GE(r.hazard[k].ci_high, r.hazard[k].hazard);
      row_passes += r.hazard[k].passes;
    }
    EXPECT_EQ(row_passes, r.passed);
    // Nothing drives a vertical drop on a static deck along it: no attempts per metre.
    EXPECT_TRUE(std::isnan(r.attempts_per_m));
  }
}

// The case approach on the static inclined deck: spheres roll and bounce down the deck, and attempts per
// metre travelled are defined and positive, as in the full simulation.
TEST(PassageProbe, AttemptsPerMetreOnTheInclinedDeck) {
  const Case c = base_case();
  PassageProbeOptions o;
  o.trials = 200;
  o.static_deck = true;
  o.seed = 3;
  o.max_time_s = 0.3;
  o.keep_trials = true;
  const PassageResult r = run_passage_probe(c, 2.0 * kMm, o);
  EXPECT_GT(r.passed, 0);
  std::int64_t attempts = 0;
  double travel = 0;
  for (const PassageTrial& t : r.trials_detail) {
    if (t.outcome == TrialOutcome::kUnresolved) continue;
    attempts += t.attempts;
    travel += t.end_y - t.y;
  }
  ASSERT_GT(travel, 0.0);
  EXPECT_DOUBLE_EQ(r.attempts_per_m, static_cast<double>(attempts) / travel);
  EXPECT_GT(r.attempts_per_m, 0.0);
}

// A diameter's numbers do not depend on which other diameters are asked for in the same call.
TEST(PassageProbe, DiametersHaveIndependentStreams) {
  const Case c = base_case();
  PassageProbeOptions o = static_vertical(40);
  const double alone[] = {2.0 * kMm};
  const double both[] = {1.0 * kMm, 2.0 * kMm};
  const auto r1 = run_passage_probe(c, alone, o);
  const auto r2 = run_passage_probe(c, both, o);
  ASSERT_EQ(r2.size(), 2u);
  expect_same(r1[0], r2[1]);
}

TEST(PassageProbe, BadOptionsAreInputErrors) {
  const Case c = base_case();
  PassageProbeOptions o;
  o.trials = 0;
  EXPECT_THROW(run_passage_probe(c, 1.0 * kMm, o), sift::core::InputError);
  o.trials = 10;
  o.max_time_s = 0;
  EXPECT_THROW(run_passage_probe(c, 1.0 * kMm, o), sift::core::InputError);
  o.max_time_s = 1;
  o.max_attempts = 0;
  EXPECT_THROW(run_passage_probe(c, 1.0 * kMm, o), sift::core::InputError);
  o.max_attempts = 1;
  EXPECT_THROW(run_passage_probe(c, -1.0 * kMm, o), sift::core::InputError);
}

}  // namespace
