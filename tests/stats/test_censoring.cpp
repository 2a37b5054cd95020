// Attempt statistics on synthetic data with a known truth: independent Bernoulli(p) attempts whose
// particles are censored (leave as oversize, or are still on the deck when the window ends), and
// clustered attempts (particles of one class that are not alike) and passings that drift in time.
// The estimators of compute_attempt_stats() must recover the truth inside their intervals; the ones it
// replaced (attempts at passage alone) must not, which keeps the regression visible.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "sift/core/random.hpp"
#include "sift/stats/attempt_stats.hpp"

namespace {

using namespace sift::core;

/// One synthetic screen class: particles fed at t = i * 1 ms, attempts 10 ms apart, each a Bernoulli
/// trial with the particle's own p; a particle leaves as oversize after `censor_at` failures (drawn
/// uniformly in [1, 2 * mean_censor]) and the window ends at `end_s` (whatever is still on the deck is
/// censored there). Events are written as the DEM writes them.
struct Synthetic {
  std::vector<AttemptEvent> attempts;
  std::vector<OutflowEvent> outflow;
  std::vector<FeedEvent> feed;
};

template <class PFn>
Synthetic make_class(std::mt19937_64& rng, int particles, PFn particle_p, int mean_censor, double end_s) {
  Synthetic s;
  for (int i = 0; i < particles; ++i) {
    const auto id = static_cast<std::uint64_t>(i);
    const double t0 = 1e-3 * i;
    s.feed.push_back({t0, id, 0, 0.0, 1e-6});
    const double p = particle_p(rng);
    const int censor_at = 1 + static_cast<int>(uniform01(rng) * 2 * mean_censor);
    for (int k = 1;; ++k) {
      const double t = t0 + 0.01 * k;
      if (t >= end_s) {  // still on the deck: its attempt in progress stays open
        s.attempts.push_back({t, id, 0, 0, 0, 0, 0, 0, k, AttemptOutcome::kOpen});
        break;
      }
      const bool pass = uniform01(rng) < p;
      s.attempts.push_back(
          {t, id, 0, 0, 0, 0, 0, 0, k, pass ? AttemptOutcome::kPass : AttemptOutcome::kFailure});
      if (pass || k == censor_at) {
        s.outflow.push_back(
            {t, id, 0, 0.1, 1e-6, t0, k, pass ? OutflowKind::kUndersize : OutflowKind::kOversize});
        break;
      }
    }
  }
  return s;
}

AttemptClassStats stats_of(const Synthetic& s) {
  const std::vector<double> d{1e-3};
  return compute_attempt_stats(d, s.attempts, s.outflow, s.feed, 0.0).front();
}

constexpr int kSets = 200;
constexpr double kEnd = 2.0;  // s: particles fed after ~1.7 s are cut by the window's end

// p = 0.05 and ~30 attempts before discharge, as in a screen where most near-size particles leave as
// oversize. Thresholds: with a correct 95 % interval the number of misses in 200 sets is binomial(200,
// 0.05), mean 10, sd 3.1; >= 90 % coverage (<= 20 misses) fails a correct interval with chance < 0.2 %.
// For the test of constant hazard at the 5 % level, <= 8 % rejections (16 of 200) likewise.
TEST(Censoring, IndependentAttemptsRecoverPAndPassTheConstantHazardTest) {
  const double p = 0.05;
  std::mt19937_64 rng(2026);
  int covered = 0, rejected = 0, tested = 0, old_rejected = 0, old_covered = 0;
  for (int set = 0; set < kSets; ++set) {
    const Synthetic s = make_class(
        rng, 1500, [p](std::mt19937_64&) { return p; }, 15, kEnd);
    const AttemptClassStats a = stats_of(s);
    if (a.p_ci_low <= p && p <= a.p_ci_high) ++covered;
    if (std::isfinite(a.constant_hazard_p_value)) {
      ++tested;
      if (a.constant_hazard_p_value < 0.05) ++rejected;
    }
    // Today's estimators before this change: 1 / mean attempts at passage, and the geometric law tested
    // on the passers' histogram alone.
    const double p_old = 1.0 / a.mean_attempts_to_pass;
    if (a.p_ci_low <= p_old && p_old <= a.p_ci_high) ++old_covered;
    if (geometric_law_p_value(a.attempts_to_pass_histogram) < 0.05) ++old_rejected;
    // The life table's hazard is p at every attempt number that has particles at risk.
    ASSERT_FALSE(a.hazard.empty());
    EXPECT_EQ(a.hazard.front().attempt, 1);
    EXPECT_EQ(a.geometric_law_p_value, a.constant_hazard_p_value);
  }
  std::printf("censoring: covered %d/%d, constant hazard rejected %d/%d; old: covered %d, rejected %d\n",
              covered, kSets, rejected, tested, old_covered, old_rejected);
  EXPECT_GE(covered, kSets * 9 / 10) << "p per attempt outside its 95 % interval too often";
  EXPECT_EQ(tested, kSets);
  EXPECT_LE(rejected, tested * 8 / 100) << "constant hazard rejected too often on independent attempts";
  // Regression check: the estimators this replaced are biased by censoring. Passers average ~10 attempts
  // (1 / p = 20), so p_old ~ 0.1 is far outside an interval of half-width ~0.004, and the truncated
  // histogram rejects the geometric law almost always.
  EXPECT_LE(old_covered, kSets / 10);
  EXPECT_GE(old_rejected, kSets / 2);
}

// Hazard falling with the attempt number (a particle that failed is likely one that sits badly): the
// test must see it.
TEST(Censoring, ConstantHazardTestRejectsAFallingHazard) {
  std::mt19937_64 rng(7);
  int rejected = 0;
  for (int set = 0; set < 20; ++set) {
    // Half the particles pass easily (p = 0.3), half hardly (p = 0.02): the pooled hazard falls with k.
    const Synthetic s = make_class(
        rng, 1500, [](std::mt19937_64& r) { return uniform01(r) < 0.5 ? 0.3 : 0.02; }, 15, kEnd);
    if (stats_of(s).constant_hazard_p_value < 0.05) ++rejected;
  }
  EXPECT_GE(rejected, 19);
}

// Clustered attempts: p varies from particle to particle (a well-placed half that passes at 0.4 per
// attempt, a badly-placed half at 0.01), so attempts of one particle are alike. The truth is the
// population ratio E[passes] / E[attempts] of this process, taken from one large sample (100,000
// particles: its standard error is ~1/8 of the 1,500-particle intervals' half-width).
TEST(Clustering, IntervalOfPPerAttemptCoversUnderClustering) {
  auto heterogeneous = [](std::mt19937_64& r) { return uniform01(r) < 0.5 ? 0.4 : 0.01; };
  std::mt19937_64 rng(99);
  const AttemptClassStats big = stats_of(make_class(rng, 100000, heterogeneous, 30, 1e9));
  const double truth = big.p_single_attempt;
  int covered = 0, wilson_covered = 0;
  double dispersion = 0;
  for (int set = 0; set < kSets; ++set) {
    const Synthetic s = make_class(rng, 1500, heterogeneous, 30, 1e9);
    const AttemptClassStats a = stats_of(s);
    if (a.p_ci_low <= truth && truth <= a.p_ci_high) ++covered;
    const Interval w = wilson_interval(a.passes, a.attempts);
    if (w.low <= truth && truth <= w.high) ++wilson_covered;
    dispersion += a.p_dispersion / kSets;
  }
  std::printf("clustered p: covered %d/%d (binomial %d), mean dispersion %.2f\n", covered, kSets,
              wilson_covered, dispersion);
  EXPECT_GE(covered, kSets * 9 / 10) << "truth " << truth << ", dispersion " << dispersion;
  EXPECT_GT(dispersion, 1.5) << "the heterogeneity should show as over-dispersion";
  // The binomial interval ignores the clustering and under-covers: the check that the test has teeth.
  EXPECT_LT(wilson_covered, covered);
  EXPECT_LT(wilson_covered, kSets * 85 / 100);
}

// Passing that drifts in time (the bed breathes: the undersize share of each 0.2 s burst of leavers is
// itself random), so the leavers are not independent trials. The dispersion from time blocks must widen
// the interval of the % passing enough to cover the long-run mean.
TEST(Clustering, IntervalOfPassingCoversUnderTemporalDrift) {
  std::mt19937_64 rng(5);
  const ScreenDesign design = [] {
    ScreenDesign d;
    d.length = 0.6;
    return d;
  }();
  const std::vector<double> diam{1e-3};
  const double mean = 0.6;
  int covered = 0, binomial_covered = 0;
  for (int set = 0; set < kSets; ++set) {
    std::vector<OutflowEvent> out;
    std::vector<FeedEvent> feed;
    double p_burst = mean;
    for (int i = 0; i < 3000; ++i) {
      const double t = 2e-3 * i;  // 6 s window, 30 bursts of 0.2 s
      if (i % 100 == 0) p_burst = mean + 0.15 * (2 * uniform01(rng) - 1);
      const bool pass = uniform01(rng) < p_burst;
      feed.push_back({t, static_cast<std::uint64_t>(i), 0, 0.0, 1e-6});
      out.push_back({t, static_cast<std::uint64_t>(i), 0, 0.3, 1e-6, t, 1,
                     pass ? OutflowKind::kUndersize : OutflowKind::kOversize});
    }
    const PassingResult r = compute_passing(design, diam, out, feed, 0.0, 10);
    const ClassPassing& c = r.classes.front();
    const Interval ci = dispersed_wilson_interval(c.fraction_passing, c.leaving_count, c.dispersion);
    if (ci.low <= mean && mean <= ci.high) ++covered;
    const Interval b = dispersed_wilson_interval(c.fraction_passing, c.leaving_count, 1.0);
    if (b.low <= mean && mean <= b.high) ++binomial_covered;
  }
  std::printf("passing drift: covered %d/%d (binomial %d)\n", covered, kSets, binomial_covered);
  EXPECT_GE(covered, kSets * 9 / 10);
  EXPECT_LT(binomial_covered, kSets * 85 / 100);
}

TEST(Clustering, IndependentParticlesHaveDispersionNearOne) {
  std::mt19937_64 rng(11);
  std::vector<AttemptHistory> h;
  for (int i = 0; i < 20000; ++i) {
    int k = 1;
    while (uniform01(rng) >= 0.2 && k < 40) ++k;
    h.push_back({k, k < 40});
  }
  const ClusteredRate r = clustered_rate(h);
  // Geometric attempts with censoring at 40: independent Bernoulli trials, dispersion 1 up to sampling
  // noise of the variance ratio (~2 % at 20,000 particles); the floor at 1 can only raise it.
  EXPECT_LT(r.dispersion, 1.08);
  EXPECT_NEAR(r.estimate, 0.2, 0.01);
}

TEST(LifeTable, HandCountedHazards) {
  // passed at 1, passed at 2, censored after 2, censored after 0, passed at 3.
  const std::vector<AttemptHistory> h{{1, true}, {2, true}, {2, false}, {0, false}, {3, true}};
  const LifeTable t = life_table(h);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0].at_risk, 4);
  EXPECT_EQ(t.rows[0].passes, 1);
  EXPECT_EQ(t.rows[1].at_risk, 3);
  EXPECT_EQ(t.rows[1].passes, 1);
  EXPECT_EQ(t.rows[2].at_risk, 1);
  EXPECT_EQ(t.rows[2].passes, 1);
  EXPECT_DOUBLE_EQ(t.rows[1].hazard, 1.0 / 3.0);
  EXPECT_EQ(t.attempts, 8);
  EXPECT_DOUBLE_EQ(t.p_per_attempt, 3.0 / 8.0);
  EXPECT_TRUE(std::isnan(t.constant_hazard_p_value));  // too few to pool into two bins
}

}  // namespace

namespace {

/// A Poisson count by inversion from core's uniform stream (the same on every standard library).
int poisson(std::mt19937_64& rng, double mean) {
  const double limit = std::exp(-mean);
  double prod = uniform01(rng);
  int k = 0;
  while (prod > limit) {
    prod *= uniform01(rng);
    ++k;
  }
  return k;
}

}  // namespace

// Attempts per metre: particles of one class travel different lengths of deck and attempt at rates that
// differ from particle to particle (a two-point frailty, 0.4 or 1.6 times the class's rate, mean 1).
// The interval of compute_attempt_stats() (ratio of sums clustered by particle, on the log scale) must
// cover the class's rate about 95 % of the time; the Poisson interval that treats every attempt as
// independent, sqrt(sum a) / sum t, must not.
TEST(AttemptsPerMetreInterval, CoversTheRateWithParticlesThatDiffer) {
  constexpr double kRate = 40.0;  // attempts per metre
  constexpr int kSets = 200, kParticles = 120;
  std::mt19937_64 rng(31);
  int covered = 0, covered_poisson = 0;
  for (int set = 0; set < kSets; ++set) {
    std::vector<FeedEvent> feed;
    std::vector<OutflowEvent> out;
    double sum_a = 0, sum_t = 0;
    for (int i = 0; i < kParticles; ++i) {
      const auto id = static_cast<std::uint64_t>(i);
      const double travel = 0.05 + 0.55 * uniform01(rng);
      const double frailty = uniform01(rng) < 0.5 ? 0.4 : 1.6;
      const int a = poisson(rng, kRate * frailty * travel);
      feed.push_back({0.01 * i, id, 0, 0.0, 1e-6});
      out.push_back({0.01 * i + 1.0, id, 0, travel, 1e-6, 0.01 * i, a, OutflowKind::kOversize});
      sum_a += a;
      sum_t += travel;
    }
    const auto stats = compute_attempt_stats(std::vector<double>{1e-3}, {}, out, feed, 0.0);
    const auto& s = stats.at(0);
    ASSERT_NEAR(s.attempts_per_m, sum_a / sum_t, 1e-9 * s.attempts_per_m);
    ASSERT_LT(s.attempts_per_m_ci_low, s.attempts_per_m);
    ASSERT_GT(s.attempts_per_m_ci_high, s.attempts_per_m);
    if (s.attempts_per_m_ci_low <= kRate && kRate <= s.attempts_per_m_ci_high) ++covered;
    const double half = 1.959963984540054 * std::sqrt(sum_a) / sum_t;
    if (std::abs(sum_a / sum_t - kRate) <= half) ++covered_poisson;
  }
  std::printf("  attempts per metre: clustered interval covers %d of %d, Poisson %d\n", covered, kSets,
              covered_poisson);
  // 95 % of 200 is 190 with a binomial sd of 3.1: 181 is 3 sd below it.
  EXPECT_GE(covered, 181);
  EXPECT_LE(covered, 199);
  EXPECT_LT(covered_poisson, 175) << "the frailty makes the Poisson interval too narrow";
}

// Landings and crossings (docs/physics.md, "Landings and crossings"): each particle travels along the deck
// and attempts as a Poisson process in distance, each attempt a landing or a crossing, and passes at an
// attempt with that kind's probability (then stops), or leaves at the end of its travel. Rates differ
// from particle to particle (a frailty f of 0.4 or 1.6). Each kind's p and attempts per metre, and their
// intervals, use the estimators of the class's own (clustered by particle), and must cover the truth
// about 95 % of the time. The truth of a rate per metre is what the ratio of sums estimates: the frail
// pass sooner and travel less, so it is the travel-weighted mean rate, sum_f f T(f) / sum_f T(f) times the
// kind's rate, with T(f) the mean travel at frailty f: a passing hazard h = f (sum of kind rate x p) per
// metre, the travel min(Exp(h), L) with L uniform on [0.1, 0.6] m, whose mean is
// (1 - (exp(-0.1 h) - exp(-0.6 h)) / (0.5 h)) / h.
TEST(AttemptKindIntervals, CoverEachKindsRateAndProbability) {
  constexpr double kLandingsPerM = 25.0, kCrossingsPerM = 15.0, kPLanding = 0.04, kPCrossing = 0.10;
  constexpr int kSets = 200, kParticles = 150;
  auto mean_travel = [&](double f) {
    const double h = f * (kLandingsPerM * kPLanding + kCrossingsPerM * kPCrossing);
    return (1.0 - (std::exp(-0.1 * h) - std::exp(-0.6 * h)) / (0.5 * h)) / h;
  };
  const double weighted =
      (0.4 * mean_travel(0.4) + 1.6 * mean_travel(1.6)) / (mean_travel(0.4) + mean_travel(1.6));
  std::mt19937_64 rng(47);
  std::array<int, 4> covered{};  // p landing, p crossing, landings per m, crossings per m
  for (int set = 0; set < kSets; ++set) {
    std::vector<FeedEvent> feed;
    std::vector<AttemptEvent> att;
    std::vector<OutflowEvent> out;
    for (int i = 0; i < kParticles; ++i) {
      const auto id = static_cast<std::uint64_t>(i);
      const double length = 0.1 + 0.5 * uniform01(rng);
      const double frailty = uniform01(rng) < 0.5 ? 0.4 : 1.6;
      const double rate = (kLandingsPerM + kCrossingsPerM) * frailty;
      feed.push_back({0.01 * i, id, 0, 0.0, 1e-6});
      double y = 0;
      int n = 0;
      bool passed = false;
      while (!passed) {
        const double step = -std::log(1.0 - uniform01(rng)) / rate;
        if (y + step > length) break;
        y += step;
        AttemptEvent a;
        a.time_s = 0.01 * i + y;
        a.particle = id;
        a.y = y;
        a.attempt_number = ++n;
        const bool crossing = uniform01(rng) < kCrossingsPerM / (kLandingsPerM + kCrossingsPerM);
        a.kind = crossing ? AttemptKind::kCrossing : AttemptKind::kLanding;
        passed = uniform01(rng) < (crossing ? kPCrossing : kPLanding);
        a.outcome = passed ? AttemptOutcome::kPass : AttemptOutcome::kFailure;
        att.push_back(a);
      }
      const double at = passed ? y : length;
      out.push_back({0.01 * i + at + 1e-3, id, 0, at, 1e-6, 0.01 * i, n,
                     passed ? OutflowKind::kUndersize : OutflowKind::kOversize});
    }
    const auto s = compute_attempt_stats(std::vector<double>{1e-3}, att, out, feed, 0.0).at(0);
    ASSERT_EQ(s.landing.attempts + s.crossing.attempts, s.attempts);
    ASSERT_EQ(s.landing.passes + s.crossing.passes, s.passes);
    // Per metre the kinds add up to the class's rate: the same travel under both.
    ASSERT_NEAR(s.landing.per_m + s.crossing.per_m, s.attempts_per_m, 1e-9 * s.attempts_per_m);
    auto in = [](double lo, double v, double hi) { return lo <= v && v <= hi; };
    covered[0] += in(s.landing.p_ci_low, kPLanding, s.landing.p_ci_high);
    covered[1] += in(s.crossing.p_ci_low, kPCrossing, s.crossing.p_ci_high);
    covered[2] += in(s.landing.per_m_ci_low, kLandingsPerM * weighted, s.landing.per_m_ci_high);
    covered[3] += in(s.crossing.per_m_ci_low, kCrossingsPerM * weighted, s.crossing.per_m_ci_high);
  }
  std::printf("  by kind, of %d: p landing %d, p crossing %d, landings/m %d, crossings/m %d\n", kSets,
              covered[0], covered[1], covered[2], covered[3]);
  // 95 % of 200 is 190 with a binomial sd of 3.1: 181 is 3 sd below it, 199 above it.
  for (int c : covered) {
    EXPECT_GE(c, 181);
    EXPECT_LE(c, 199);
  }
}
