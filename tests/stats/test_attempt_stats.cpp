// Attempt statistics and passings from hand-made event sets, where every expected number is worked out by
// hand from the events listed in the test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sift/core/errors.hpp"
#include "sift/stats/attempt_stats.hpp"

namespace {

using namespace sift::core;

// Published Wilson 95 % intervals are given to 4 decimals; 6e-5 allows their rounding (5e-5) and no more.
constexpr double kTableTol = 6e-5;

TEST(Wilson, MatchesTabulatedIntervals) {
  const Interval a = wilson_interval(5, 10);
  EXPECT_NEAR(a.low, 0.2366, kTableTol);
  EXPECT_NEAR(a.high, 0.7634, kTableTol);
  const Interval b = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(b.low, 0.0);
  EXPECT_NEAR(b.high, 0.2775, kTableTol);
  const Interval c = wilson_interval(81, 263);
  EXPECT_NEAR(c.low, 0.2553, kTableTol);
  EXPECT_NEAR(c.high, 0.3662, kTableTol);
  const Interval d = wilson_interval(10, 10);
  EXPECT_NEAR(d.low, 0.7225, kTableTol);
  EXPECT_LE(d.high, 1.0);
  EXPECT_NEAR(d.high, 1.0, 1e-12);
}

TEST(Wilson, NoTrialsIsTotalIgnoranceAndWiderLevelIsWider) {
  const Interval none = wilson_interval(0, 0);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_EQ(none.high, 1.0);
  const Interval i95 = wilson_interval(30, 100);
  const Interval i99 = wilson_interval(30, 100, 2.5758293035489);
  EXPECT_LT(i99.low, i95.low);
  EXPECT_GT(i99.high, i95.high);
}

std::vector<std::int64_t> histogram_of(const std::vector<int>& k) {
  std::vector<std::int64_t> h;
  for (int v : k) {
    if (h.size() < static_cast<std::size_t>(v)) h.resize(static_cast<std::size_t>(v), 0);
    ++h[static_cast<std::size_t>(v) - 1];
  }
  return h;
}

TEST(GeometricLaw, ExactGeometricCountsFitPerfectly) {
  // 1000 passes with p = 0.3, counts rounded from n p q^(k-1): the statistic is only rounding noise.
  std::vector<std::int64_t> h;
  double q_pow = 1;
  for (int k = 1; k <= 40; ++k) {
    h.push_back(std::llround(1000 * 0.3 * q_pow));
    q_pow *= 0.7;
  }
  EXPECT_GT(geometric_law_p_value(h), 0.99);
}

TEST(GeometricLaw, RandomGeometricSamplesAreRejectedAtTheNominalRate) {
  // Under the null the p-value is (close to) uniform: at the 5 % level about 5 % of 400 samples are
  // rejected. Binomial(400, 0.05) has mean 20 and sd 4.4; [6, 40] is > 3 sd either side, so a test that
  // is miscalibrated (or always/never rejects) fails while the real one passes for any seed sequence.
  std::mt19937_64 rng(12345);
  std::geometric_distribution<int> g(0.25);  // failures before the first success: k = value + 1
  int rejected = 0;
  for (int s = 0; s < 400; ++s) {
    std::vector<int> k(500);
    for (int& v : k) v = g(rng) + 1;
    const double pv = geometric_law_p_value(histogram_of(k));
    ASSERT_FALSE(std::isnan(pv));
    if (pv < 0.05) ++rejected;
  }
  EXPECT_GE(rejected, 6);
  EXPECT_LE(rejected, 40);
}

TEST(GeometricLaw, RejectsConstantAndTooRegularAttemptNumbers) {
  EXPECT_LT(geometric_law_p_value(histogram_of(std::vector<int>(200, 3))), 1e-6);
  // Uniform on 1..6 has the right support but not the geometric shape.
  std::vector<int> uniform;
  for (int i = 0; i < 600; ++i) uniform.push_back(1 + i % 6);
  EXPECT_LT(geometric_law_p_value(histogram_of(uniform)), 1e-6);
}

TEST(GeometricLaw, UntestableSamplesAreNaN) {
  EXPECT_TRUE(std::isnan(geometric_law_p_value({})));
  // Everything at the first attempt is geometric with p = 1: no degree of freedom is left to test.
  EXPECT_TRUE(std::isnan(geometric_law_p_value(histogram_of(std::vector<int>(50, 1)))));
}

AttemptEvent attempt(double t, std::uint64_t id, int cls, AttemptOutcome o, int number = 1) {
  AttemptEvent a;
  a.time_s = t;
  a.particle = id;
  a.size_class = cls;
  a.outcome = o;
  a.attempt_number = number;
  return a;
}
OutflowEvent outflow(double t, std::uint64_t id, int cls, double y, double m, double fed_t, int attempts,
                     OutflowKind kind) {
  OutflowEvent o;
  o.time_s = t;
  o.particle = id;
  o.size_class = cls;
  o.y = y;
  o.mass_kg = m;
  o.fed_time_s = fed_t;
  o.attempts = attempts;
  o.kind = kind;
  return o;
}
FeedEvent fed(double t, std::uint64_t id, int cls, double y, double m) {
  FeedEvent f;
  f.time_s = t;
  f.particle = id;
  f.size_class = cls;
  f.y = y;
  f.mass_kg = m;
  return f;
}

constexpr auto kU = OutflowKind::kUndersize;
constexpr auto kO = OutflowKind::kOversize;
constexpr auto kP = AttemptOutcome::kPass;
constexpr auto kF = AttemptOutcome::kFailure;

TEST(AttemptStats, CountsOnlyClosedAttemptsInTheSteadyWindow) {
  const std::vector<double> d = {1e-3, 2e-3};
  const std::vector<AttemptEvent> a = {
      attempt(0.5, 1, 0, kF),  // before the window: ignored
      attempt(1.0, 1, 0, kF),  // at the window start: counted
      attempt(1.1, 1, 0, kF), attempt(1.2, 1, 0, kP), attempt(1.3, 2, 0, AttemptOutcome::kOpen),
      attempt(1.4, 3, 1, kF), attempt(1.5, 3, 1, kF), attempt(1.6, 3, 1, kF),
      attempt(1.7, 3, 1, kF)};
  const auto s = compute_attempt_stats(d, a, {}, {}, 1.0);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].diameter, 1e-3);
  EXPECT_EQ(s[0].attempts, 3);
  EXPECT_EQ(s[0].passes, 1);
  EXPECT_DOUBLE_EQ(s[0].p_single_attempt, 1.0 / 3.0);
  const Interval ci = wilson_interval(1, 3);
  EXPECT_EQ(s[0].p_ci_low, ci.low);
  EXPECT_EQ(s[0].p_ci_high, ci.high);
  EXPECT_EQ(s[1].attempts, 4);
  EXPECT_EQ(s[1].passes, 0);
  EXPECT_EQ(s[1].p_single_attempt, 0.0);
  // Nobody of either class left the deck: the per-particle statistics are undefined.
  EXPECT_TRUE(std::isnan(s[0].mean_attempts_to_pass));
  EXPECT_TRUE(std::isnan(s[0].attempts_per_m));
  EXPECT_TRUE(std::isnan(s[0].mean_residence_time_s));
}

TEST(AttemptStats, PerParticleStatisticsOfThoseThatLeft) {
  const std::vector<double> d = {1e-3};
  const std::vector<FeedEvent> f = {fed(0.0, 1, 0, 0.02, 1e-6), fed(0.1, 2, 0, 0.04, 1e-6),
                                    fed(0.2, 3, 0, 0.01, 1e-6), fed(0.3, 4, 0, 0.03, 1e-6)};
  const std::vector<OutflowEvent> o = {
      outflow(0.9, 4, 0, 0.50, 1e-6, 0.3, 9, kU),  // before the window: ignored
      outflow(1.2, 1, 0, 0.22, 1e-6, 0.0, 2, kU),  // travelled 0.20 m, 2 attempts, 1.2 s on deck
      outflow(1.5, 2, 0, 0.34, 1e-6, 0.1, 4, kU),  // 0.30 m, 4 attempts, 1.4 s
      outflow(2.0, 3, 0, 0.61, 1e-6, 0.2, 6, kO),  // oversize: 0.60 m, 6 attempts, 1.8 s
  };
  const auto s = compute_attempt_stats(d, {}, o, f, 1.0);
  ASSERT_EQ(s.size(), 1u);
  // Sums of differences of decimal fractions: a few ulps of rounding, hence the 1e-12 tolerance.
  EXPECT_NEAR(s[0].attempts_per_m, (2.0 + 4.0 + 6.0) / (0.20 + 0.30 + 0.60), 1e-12);
  EXPECT_NEAR(s[0].mean_residence_time_s, (1.2 + 1.4 + 1.8) / 3.0, 1e-12);
  // Attempt number at passage: undersize only (2 and 4).
  EXPECT_DOUBLE_EQ(s[0].mean_attempts_to_pass, 3.0);
  EXPECT_EQ(s[0].attempts_to_pass_histogram, (std::vector<std::int64_t>{0, 1, 0, 1}));
}

TEST(Passing, FractionsAndAlongDeckDistribution) {
  ScreenDesign design;
  design.length = 0.6;
  const std::vector<double> d = {1e-3, 2e-3};
  const std::vector<FeedEvent> f = {fed(0.5, 1, 0, 0.02, 9.0),  // before the window: not counted as fed
                                    fed(1.0, 2, 0, 0.02, 1.0), fed(1.1, 3, 0, 0.02, 2.0),
                                    fed(1.2, 4, 0, 0.02, 3.0), fed(1.3, 5, 0, 0.02, 4.0),
                                    fed(1.4, 6, 1, 0.02, 5.0)};
  const std::vector<OutflowEvent> o = {
      outflow(0.9, 1, 0, 0.10, 9.0, 0.5, 1, kU),   // left before the window: not counted
      outflow(1.5, 2, 0, 0.10, 1.0, 1.0, 1, kU),   // segment 0 of [0, .2), [.2, .4), [.4, .6]
      outflow(1.6, 3, 0, 0.30, 2.0, 1.1, 1, kU),   // segment 1
      outflow(1.7, 4, 0, 0.60, 3.0, 1.2, 1, kU),   // exactly L: the last segment
      outflow(1.8, 5, 0, -1e-4, 0.5, 1.3, 1, kU),  // a hair before y = 0: the first segment
      outflow(1.9, 6, 1, 0.70, 5.0, 1.4, 3, kO),   // oversize: not passing
      outflow(1.95, 7, 0, 0.70, 3.5, 0.2, 2, kO),  // oversize of class 0 (fed before the window)
  };
  const PassingResult r = compute_passing(design, d, o, f, 1.0, 3);
  EXPECT_EQ(r.design.length, 0.6);
  ASSERT_EQ(r.classes.size(), 2u);
  const auto& c0 = r.classes[0];
  EXPECT_EQ(c0.fed_count, 4);
  EXPECT_EQ(c0.fed_mass_kg, 10.0);
  EXPECT_EQ(c0.passed_count, 4);
  EXPECT_EQ(c0.passed_mass_kg, 6.5);
  EXPECT_EQ(c0.leaving_count, 5);  // passing is the undersize share of what left: 6.5 / (6.5 + 3.5)
  EXPECT_DOUBLE_EQ(c0.fraction_passing, 0.65);
  ASSERT_EQ(c0.along_deck_fraction.size(), 3u);
  EXPECT_DOUBLE_EQ(c0.along_deck_fraction[0], 0.15);
  EXPECT_DOUBLE_EQ(c0.along_deck_fraction[1], 0.20);
  EXPECT_DOUBLE_EQ(c0.along_deck_fraction[2], 0.30);
  const auto& c1 = r.classes[1];
  EXPECT_EQ(c1.fed_count, 1);
  EXPECT_EQ(c1.passed_count, 0);
  EXPECT_EQ(c1.fraction_passing, 0.0);
  EXPECT_EQ(r.partition_to_oversize()[1], 1.0);
}

TEST(Passing, ClassWithoutFeedPassesNothingAndSegmentsMustBePositive) {
  ScreenDesign design;
  const std::vector<double> d = {1e-3};
  const PassingResult r = compute_passing(design, d, {}, {}, 0.0, 10);
  EXPECT_EQ(r.classes[0].fraction_passing, 0.0);
  EXPECT_EQ(r.classes[0].along_deck_fraction, std::vector<double>(10, 0.0));
  EXPECT_THROW(compute_passing(design, d, {}, {}, 0.0, 0), InputError);
}

TEST(MassBalance, SumsAbsoluteClassErrors) {
  // Counts balance exactly (integers); the error weighs a count imbalance with the class's particle mass.
  std::vector<ClassSummary> s(3);
  s[0] = {1e-3, 4, 2, 1, 1, 0.4, 0.2, 0.1, 0.1};   // balanced
  s[1] = {2e-3, 4, 3, 2, 0, 1.0, 0.75, 0.5, 0.0};  // one 0.25 kg particle too many out: must not cancel
  s[2] = {3e-3, 3, 1, 1, 0, 3.0, 1.0, 1.0, 0.0};   // one 1 kg particle missing
  EXPECT_DOUBLE_EQ(mass_balance_error_kg(s), 1.25);
  // Masses that are count x mass in floating point do not count as an imbalance.
  const double m = 4.1887902047863905e-6;
  std::vector<ClassSummary> f = {{2e-3, 7, 3, 2, 2, 7 * m, 3 * m, 2 * m, 2 * m}};
  EXPECT_EQ(mass_balance_error_kg(f), 0.0);
}

TEST(AttemptStats, EventOfUnknownClassIsAnInputError) {
  const std::vector<double> d = {1e-3};
  const std::vector<AttemptEvent> a = {attempt(1.0, 1, 2, kF)};
  try {
    compute_attempt_stats(d, a, {}, {}, 0.0);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.field().find("size_class"), std::string::npos);
    EXPECT_EQ(e.value(), "2");
  }
}

}  // namespace
