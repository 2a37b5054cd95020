// Model discrepancy (calibration/discrepancy.hpp): where the model's form is wrong by a known amount, the
// parameter band misses the truth at designs the fit has not seen and the total band (parameter +
// discrepancy learned from the leave-one-design-out residuals) covers it at about the nominal rate.
//
// The truth: `shape-constant` at (1.4, 0.6, 140 /m) with every class's attempts multiplied by
// exp(beta (ln(a_y / a_x))^2), beta = 0.8 (an additive bias on the cloglog scale ln(-ln(1 - P)), on which
// the discrepancy is learned): nothing at the square deck, x2.6 at the 3x slots, x4.6 at the 4x ones, a
// bias that grows with the slot's elongation either way and that the model, whose exponent is monotone in
// the shape ratio, cannot absorb. Fitted by `shape-constant` itself to the seven designs of the shape
// series (2,000 particles per class), predicted at six other designs: slots 1.25x, 2.5x (between the
// calibration designs) and 4x (beyond them) along and across.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "sift/calibration/bands.hpp"
#include "sift/calibration/discrepancy.hpp"
#include "sift/calibration/domain.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/core/errors.hpp"
#include "sift/process_models/partition.hpp"
#include "synthetic.hpp"

namespace cal = sift::calibration;
namespace pm = sift::process_models;

namespace {

constexpr double kBeta = 0.8;
const std::vector<double> kTheta = {1.4, 0.6, 140.0};

double bias(const sift::core::ScreenDesign& d) {
  const double lr = std::log(d.aperture_y / d.aperture_x);
  return kBeta * lr * lr;
}

/// The true passing of each class at design d: the model's, shifted by the bias on the cloglog scale.
std::vector<double> truth(const pm::ModelEntry& m, const sift::core::ScreenDesign& d) {
  const auto p = m.predict(d, sift::testing::feed8(), kTheta, 1);
  std::vector<double> out;
  for (const auto& c : p.classes) {
    const double f = c.fraction_passing;
    out.push_back(f > 0 && f < 1 ? -std::expm1(-std::exp(std::log(-std::log1p(-f)) + bias(d))) : f);
  }
  return out;
}

std::vector<cal::DesignData> draw(const pm::ModelEntry& m, const std::vector<sift::core::ScreenDesign>& ds,
                                  double fed, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<cal::DesignData> out;
  for (const auto& s : ds) {
    cal::DesignData dd;
    dd.name = s.name;
    dd.source = "synthetic";
    dd.design = s;
    dd.feed = sift::testing::feed8();
    dd.segments = 1;
    dd.observed.design = s;
    const auto t = truth(m, s);
    for (std::size_t k = 0; k < t.size(); ++k) {
      sift::core::ClassPassing o;
      o.diameter = dd.feed.classes[k].diameter;
      o.fed_count = fed;
      std::binomial_distribution<long long> b(static_cast<long long>(fed), t[k]);
      o.passed_count = static_cast<double>(b(rng));
      o.fraction_passing = o.passed_count / fed;
      o.along_deck_fraction = {o.fraction_passing};
      dd.observed.classes.push_back(o);
    }
    out.push_back(std::move(dd));
  }
  return out;
}

std::vector<sift::core::ScreenDesign> test_designs() {
  std::vector<sift::core::ScreenDesign> out;
  const sift::core::ScreenDesign base;
  const double oa = base.open_area();
  for (double f : {1.25, 2.5, 4.0}) {
    auto along = base;
    along.aperture_y = f * base.aperture_y;
    along.bar_y = sift::core::bar_for_open_area(along.aperture_y, base.pitch_x(), base.aperture_x, oa);
    out.push_back(along);
    auto across = base;
    across.aperture_x = f * base.aperture_x;
    across.bar_x = sift::core::bar_for_open_area(across.aperture_x, base.pitch_y(), base.aperture_y, oa);
    out.push_back(across);
  }
  return out;
}

struct Coverage {
  int total = 0, parameter = 0, combined = 0;
  double parameter_width_pp = 0, combined_width_pp = 0;
  int d50_total = 0, d50_parameter = 0, d50_combined = 0;
};

TEST(Discrepancy, TotalBandCoversAWrongModelWhereTheParameterBandDoesNot) {
  const auto model = pm::find_model("shape-constant");
  const auto train = sift::testing::shape_series();
  const auto tests = test_designs();
  const auto feed = sift::testing::feed8();
  Coverage c;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto data = draw(model, train, 2000, 500 + seed);
    const auto fit = cal::fit_model(model, data);
    ASSERT_TRUE(fit.discrepancy.available());
    std::vector<double> theta;
    for (const auto& p : fit.parameters) theta.push_back(p.value);
    const cal::ParameterCovariance cov{fit.working_covariance, cal::t_multiplier(fit.confidence, fit.dof)};
    for (const auto& d : tests) {
      const auto pb = cal::predict_with_bands(model, theta, cov, d, feed, 1);
      ASSERT_TRUE(pb.has_bands);
      const auto dom = cal::check_domain(fit.domain, model, theta, d, feed, 1);
      const auto tb = cal::total_bands(pb, fit.discrepancy, dom.distance_spans);
      ASSERT_TRUE(tb.has_bands);
      const auto t = truth(model, d);
      std::vector<double> diam, part;
      for (std::size_t k = 0; k < t.size(); ++k) {
        diam.push_back(feed.classes[k].diameter);
        part.push_back(1 - t[k]);
      }
      const double d50 = pm::summarize_partition(diam, part).d50;
      if (std::isfinite(d50) && std::isfinite(tb.d50.low)) {
        ++c.d50_total;
        c.d50_parameter += pb.d50.low <= d50 && d50 <= pb.d50.high;
        c.d50_combined += tb.d50.low <= d50 && d50 <= tb.d50.high;
      }
      for (std::size_t k = 0; k < t.size(); ++k) {
        // Passable and not trivially passing whole (a class at 99.9 % or more is covered by any band).
        if (!(feed.classes[k].diameter < std::min(d.aperture_x, d.aperture_y)) || t[k] > 0.999) continue;
        const auto& p = pb.classes[k].passing;
        const auto& q = tb.classes[k].passing;
        // The total band contains the parameter band: it adds a variance, never removes one.
        EXPECT_LE(q.low, p.low + 1e-12);
        EXPECT_GE(q.high, p.high - 1e-12);
        ++c.total;
        c.parameter += p.low <= t[k] && t[k] <= p.high;
        c.combined += q.low <= t[k] && t[k] <= q.high;
        c.parameter_width_pp += 100 * (p.high - p.low);
        c.combined_width_pp += 100 * (q.high - q.low);
      }
    }
  }
  std::printf("%d class points: parameter band covers %d (mean width %.2f pp), total band %d (%.2f pp)\n",
              c.total, c.parameter, c.parameter_width_pp / c.total, c.combined,
              c.combined_width_pp / c.total);
  std::printf("d50: parameter band covers %d of %d, total band %d\n", c.d50_parameter, c.d50_total,
              c.d50_combined);
  ASSERT_GT(c.total, 200);
  // The target of issue 23: >= 90 % of the held-out class points inside the total 95 % band.
  EXPECT_GE(c.combined, c.total * 90 / 100);
  // And the parameter band alone fails it by far: below 60 %, where a correct band would be near 95 %.
  EXPECT_LT(c.parameter, c.total * 60 / 100);
  // d50, one number per design and seed (120): the total band >= 90 %, the parameter band below half.
  ASSERT_GT(c.d50_total, 100);
  EXPECT_GE(c.d50_combined, c.d50_total * 90 / 100);
  EXPECT_LT(c.d50_parameter, c.d50_total / 2);
  // Not absurdly wide: on average under 40 percentage points (the bias moves a class by up to ~35 pp).
  EXPECT_LT(c.combined_width_pp / c.total, 40.0);
}

// Where the model is right, the discrepancy learned is small: the counting noise is in the likelihood, so
// the residuals it explains are not charged to the model.
TEST(Discrepancy, RightModelLearnsASmallDiscrepancy) {
  const auto model = pm::find_model("shape-constant");
  const auto data = sift::testing::synthesize(model, kTheta, sift::testing::shape_series(), 2000, 1, 41);
  const auto fit = cal::fit_model(model, data);
  ASSERT_TRUE(fit.discrepancy.available());
  // 0.1 on the cloglog scale is 10 % in the attempts, 3.5 pp at 50 %: against 0.3-1.0 for the biased series.
  EXPECT_LT(fit.discrepancy.passing.sigma(0.5), 0.1);
}

TEST(Discrepancy, FitFileRoundTripAndOldFilesHaveNone) {
  const auto model = pm::find_model("shape-constant");
  const auto data = draw(model, sift::testing::shape_series(), 2000, 7);
  const auto fit = cal::fit_model(model, data);
  ASSERT_TRUE(fit.discrepancy.available());
  EXPECT_GT(fit.discrepancy.passing.sigma(0.5), 0.2);  // the bias is up to 1.0 on the cloglog scale
  auto j = cal::fit_file_json(fit, data);
  const auto back = cal::parse_fit_json(j.dump(), "fit.json");
  EXPECT_TRUE(back.discrepancy.available());
  EXPECT_DOUBLE_EQ(back.discrepancy.passing.s0, fit.discrepancy.passing.s0);
  EXPECT_DOUBLE_EQ(back.discrepancy.passing.s1, fit.discrepancy.passing.s1);
  EXPECT_DOUBLE_EQ(back.discrepancy.passing.t, fit.discrepancy.passing.t);
  EXPECT_EQ(back.discrepancy.d50.available, fit.discrepancy.d50.available);
  j.erase("discrepancy");
  EXPECT_FALSE(cal::parse_fit_json(j.dump(), "fit.json").discrepancy.available());
  j["discrepancy"] = {{"passing", {{"available", true}, {"s0", -1}, {"s1", 0}, {"t", 2}}}};
  EXPECT_THROW(cal::parse_fit_json(j.dump(), "fit.json"), sift::core::InputError);
}

TEST(Discrepancy, ScaleGrowsWithDistanceWhenTheResidualsDo) {
  // Residuals +-(0.1 + 0.5 dist) at distances 0.1 .. 1 over ten designs, no noise: s1 must come out near
  // 0.5 and s0 small; the fitted sigma at distance 1 well above that at 0.1.
  std::vector<cal::DiscrepancyPoint> pts;
  for (std::size_t j = 0; j < 10; ++j) {
    const double dist = 0.1 * static_cast<double>(j + 1);
    for (int s : {-1, 1}) pts.push_back({j, dist, s * std::hypot(0.1, 0.5 * dist), 0.0});
  }
  const auto sc = cal::fit_discrepancy_scale(pts, 0.95);
  ASSERT_TRUE(sc.available);
  // Exact in the limit of a continuous grid; the grid step after two refinements is ~0.3 % in ln s.
  EXPECT_NEAR(sc.s0, 0.1, 0.01);
  EXPECT_NEAR(sc.s1, 0.5, 0.02);
  EXPECT_NEAR(sc.t, cal::t_multiplier(0.95, 8), 1e-12);
  // Two designs are not enough.
  std::vector<cal::DiscrepancyPoint> two(pts.begin(), pts.begin() + 4);
  EXPECT_FALSE(cal::fit_discrepancy_scale(two, 0.95).available);
}

}  // namespace
