// Prediction bands: fitted to noisy synthetic data drawn from known parameters, the 95 % band of every
// class's passing (and of d50) must contain the true model value at the nominal rate, for a design in the
// fit and for one held out of it; without noise the band collapses onto the prediction.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sift/calibration/bands.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/process_models/partition.hpp"
#include "synthetic.hpp"

namespace cal = sift::calibration;
namespace pm = sift::process_models;

namespace {

cal::ParameterCovariance covariance_of(const cal::FitResult& f) {
  return {f.working_covariance, cal::t_multiplier(f.confidence, f.dof)};
}

struct Tally {
  int covered = 0, total = 0;
  int d50_covered = 0, d50_total = 0;
};

/// 100 seeds of the shape series with 2,000 particles per class; design `probe` predicted from fits to
/// all designs except `held_out` (-1: all designs fitted). 100 rather than fewer: the class bands of one
/// seed miss together, so coverage is known to about +-3 % from 100 seeds (40 gave 86 % for the lane
/// model's held-out design, where 200 give 92 %).
Tally coverage(const std::string& name, const std::vector<double>& truth, int probe, int held_out) {
  const auto model = pm::find_model(name);
  const auto designs = sift::testing::shape_series();
  cal::FitOptions o;
  o.leave_one_out = false;
  Tally t;
  for (int seed = 1; seed <= 100; ++seed) {
    auto data = sift::testing::synthesize(model, truth, designs, 2000, 1, 100 + seed);
    if (held_out >= 0) data.erase(data.begin() + held_out);
    const auto fit = cal::fit_model(model, data, o);
    std::vector<double> theta;
    for (const auto& p : fit.parameters) theta.push_back(p.value);
    const auto feed = sift::testing::feed8();
    const auto b = cal::predict_with_bands(model, theta, covariance_of(fit), designs[probe], feed, 1);
    EXPECT_TRUE(b.has_bands);
    const auto exact = model.predict(designs[probe], feed, truth, 1);
    for (std::size_t c = 0; c < b.classes.size(); ++c) {
      const double f = exact.classes[c].fraction_passing;
      if (f <= 0 || f >= 1) continue;  // structural: the band is the point, checked below
      ++t.total;
      const auto& band = b.classes[c].passing;
      EXPECT_LE(band.low, band.value);
      EXPECT_GE(band.high, band.value);
      if (band.low <= f && f <= band.high) ++t.covered;
    }
    std::vector<double> d;
    for (const auto& c : exact.classes) d.push_back(c.diameter);
    const double d50 = pm::summarize_partition(d, exact.partition_to_oversize()).d50;
    if (std::isfinite(d50) && std::isfinite(b.d50.low)) {
      ++t.d50_total;
      if (b.d50.low <= d50 && d50 <= b.d50.high) ++t.d50_covered;
    }
  }
  return t;
}

// Thresholds: class bands of one seed are correlated (they share the fitted parameters), so the 100 x ~6
// checks are worth fewer independent ones; >= 88 % against a nominal 95 % leaves room for that and for
// the first-order approximation, while bands half as wide as they should be (~68 %) fail.
TEST(PredictionBands, CoverTheTruthForAFittedDesign) {
  const auto t = coverage("shape-constant", {1.4, 0.6, 140.0}, 3, -1);
  std::printf("fitted design: %d/%d class bands, %d/%d d50 bands cover the truth\n", t.covered, t.total,
              t.d50_covered, t.d50_total);
  ASSERT_GT(t.total, 300);
  EXPECT_GE(t.covered, t.total * 88 / 100);
  // d50 is one number per seed (100 checks): >= 80 % fails a correct band with chance < 1e-4.
  EXPECT_GE(t.d50_covered, t.d50_total * 80 / 100);
}

TEST(PredictionBands, CoverTheTruthForAHeldOutDesign) {
  const auto t = coverage("shape-constant", {1.4, 0.6, 140.0}, 4, 4);
  std::printf("held-out design: %d/%d class bands, %d/%d d50 bands cover the truth\n", t.covered, t.total,
              t.d50_covered, t.d50_total);
  ASSERT_GT(t.total, 300);
  EXPECT_GE(t.covered, t.total * 88 / 100);
}

// The lane model (the aperture-shape study's best by leave-one-design-out, docs/models.md) at the
// parameters fitted to the study: its bands carry a fourth parameter, the lateral diffusivity, through a
// closed form that is not linear in it, so they are checked on their own. Same thresholds as above.
const std::vector<double> kLanesTruth = {0.52, 0.052, 16.4, 1.5e-4};

TEST(PredictionBands, LaneModelCoversTheTruthForAFittedDesign) {
  const auto t = coverage("shape-lanes", kLanesTruth, 3, -1);
  std::printf("shape-lanes, fitted design: %d/%d class bands, %d/%d d50 bands cover the truth\n", t.covered,
              t.total, t.d50_covered, t.d50_total);
  ASSERT_GT(t.total, 300);
  EXPECT_GE(t.covered, t.total * 88 / 100);
  EXPECT_GE(t.d50_covered, t.d50_total * 80 / 100);
}

TEST(PredictionBands, LaneModelCoversTheTruthForAHeldOutDesign) {
  const auto t = coverage("shape-lanes", kLanesTruth, 4, 4);
  std::printf("shape-lanes, held-out design: %d/%d class bands, %d/%d d50 bands cover the truth\n", t.covered,
              t.total, t.d50_covered, t.d50_total);
  ASSERT_GT(t.total, 300);
  EXPECT_GE(t.covered, t.total * 88 / 100);
}

TEST(PredictionBands, WithoutCovarianceTheBandIsThePoint) {
  const auto model = pm::find_model("geometric-constant");
  const std::vector<double> theta{300.0};
  const auto b =
      cal::predict_with_bands(model, theta, {}, sift::testing::shape_series()[0], sift::testing::feed8(), 10);
  EXPECT_FALSE(b.has_bands);
  for (const auto& c : b.classes) {
    EXPECT_EQ(c.passing.low, c.passing.value);
    EXPECT_EQ(c.passing.high, c.passing.value);
    EXPECT_EQ(c.along_deck.size(), 10u);
  }
}

TEST(PredictionBands, StructuralZerosStayPointsAndBandsWidenWithVariance) {
  const auto model = pm::find_model("geometric-constant");
  const std::vector<double> theta{300.0};
  const auto design = sift::testing::shape_series()[0];
  const auto feed = sift::testing::feed8();
  const auto narrow = cal::predict_with_bands(model, theta, {{1e-4}, 1.96}, design, feed, 1);
  const auto wide = cal::predict_with_bands(model, theta, {{1e-2}, 1.96}, design, feed, 1);
  for (std::size_t c = 0; c < narrow.classes.size(); ++c) {
    const auto& n = narrow.classes[c].passing;
    const auto& w = wide.classes[c].passing;
    if (feed.classes[c].diameter >= design.aperture_x) {  // cannot pass: exactly 0, no band
      EXPECT_EQ(n.value, 0.0);
      EXPECT_EQ(n.high, 0.0);
      continue;
    }
    if (n.value > 0.999) continue;  // the finest classes all pass: a point within rounding
    EXPECT_LT(w.low, n.low);
    EXPECT_GT(w.high, n.high);
    // ln(attempts) known to 1 % (variance 1e-4): P = 1 - (1-p)^n moves by ~ -ln(1-P) (1-P) x 1 %.
    const double p = n.value, expect = 1.96 * 0.01 * -std::log(1 - p) * (1 - p);
    EXPECT_NEAR(0.5 * (n.high - n.low), expect, 0.05 * expect + 1e-9);
  }
}

}  // namespace
