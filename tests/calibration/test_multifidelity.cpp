// Multi-fidelity calibration: single-particle probe data at every design of the shape series fix the
// shape law; DEM passings at three designs fix the attempts per metre and the bed discrepancy. Data are
// drawn from bed-shape-constant with known parameters (binomial noise on both); the joint fit recovers
// them within its intervals and predicts the four designs without DEM better than the best DEM-only
// model fitted to the same three.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sift/calibration/fit.hpp"
#include "sift/core/errors.hpp"
#include "synthetic.hpp"

namespace cal = sift::calibration;
namespace pm = sift::process_models;

namespace {

// exponent, shape_sensitivity, bed_ratio, bed_ratio_slope, attempts_per_m
const std::vector<double> kTruth = {1.4, 0.6, 0.7, -1.5, 140.0};

/// Probe points drawn from the truth's single-particle law: `attempts` per diameter.
cal::DesignData probe_of(const pm::ModelEntry& m, const sift::core::ScreenDesign& s, double attempts,
                         std::mt19937_64& rng) {
  cal::DesignData d;
  d.name = s.name + " (probe)";
  d.source = "synthetic probe";
  d.design = s;
  d.feed = sift::testing::feed8();
  for (const auto& c : d.feed.classes) {
    const double p = m.single_particle(s, c.diameter, kTruth);
    if (!(p > 0)) continue;
    std::binomial_distribution<long long> b(static_cast<long long>(attempts), p);
    d.probe.push_back({c.diameter, attempts, static_cast<double>(b(rng)), 1.0});
  }
  return d;
}

double rmse_pp(const pm::ModelEntry& m, const std::vector<double>& theta, const cal::DesignData& dd,
               const pm::ModelEntry& truth_model) {
  const auto pred = m.predict(dd.design, dd.feed, theta, 1);
  const auto exact = truth_model.predict(dd.design, dd.feed, kTruth, 1);
  double s = 0;
  for (std::size_t c = 0; c < pred.classes.size(); ++c) {
    const double e = 100 * (pred.classes[c].fraction_passing - exact.classes[c].fraction_passing);
    s += e * e;
  }
  return std::sqrt(s / pred.classes.size());
}

TEST(MultiFidelity, ProbeEverywhereAndDemAtThreeDesignsPredictTheOthers) {
  const auto bed = pm::find_model("bed-shape-constant");
  const auto designs = sift::testing::shape_series();  // square, along/across x 1.5, 2, 3
  // DEM at the square and the two 2x slots (indices 0, 3, 4), probe at all seven.
  const std::vector<std::size_t> dem = {0, 3, 4};
  cal::FitOptions o;
  o.leave_one_out = false;
  int covered[5] = {0, 0, 0, 0, 0};
  double mf_err = 0, dem_only_err = 0;
  const int seeds = 10;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937_64 rng(500 + seed);
    const auto all = sift::testing::synthesize(bed, kTruth, designs, 3000, 1, 900 + seed);
    std::vector<cal::DesignData> joint, dem_only;
    for (std::size_t k : dem) {
      joint.push_back(all[k]);
      dem_only.push_back(all[k]);
    }
    for (const auto& s : designs) joint.push_back(probe_of(bed, s, 20000, rng));
    const auto fit = cal::fit_model(bed, joint, o);
    ASSERT_TRUE(fit.identifiable) << "seed " << seed;
    std::vector<double> theta;
    for (std::size_t j = 0; j < kTruth.size(); ++j) {
      const auto& p = fit.parameters[j];
      theta.push_back(p.value);
      if (p.ci_low <= kTruth[j] && kTruth[j] <= p.ci_high) ++covered[j];
    }
    // The best DEM-only model of the same family without probe data: shape-constant on the 3 designs.
    const auto shape = pm::find_model("shape-constant");
    const auto f2 = cal::fit_model(shape, dem_only, o);
    std::vector<double> t2;
    for (const auto& p : f2.parameters) t2.push_back(p.value);
    for (std::size_t k = 0; k < designs.size(); ++k) {
      if (k == 0 || k == 3 || k == 4) continue;
      mf_err += rmse_pp(bed, theta, all[k], bed) / (4.0 * seeds);
      dem_only_err += rmse_pp(shape, t2, all[k], bed) / (4.0 * seeds);
    }
  }
  std::printf(
      "coverage per parameter (of %d): %d %d %d %d %d; mean RMSE on the 4 designs without DEM: "
      "multi-fidelity %.3f pp, DEM-only shape-constant %.3f pp\n",
      seeds, covered[0], covered[1], covered[2], covered[3], covered[4], mf_err, dem_only_err);
  // >= 8 of 10 seeds: a correct 95 % interval fails that with probability 0.012 (binomial(10, 0.95)).
  for (int j = 0; j < 5; ++j) EXPECT_GE(covered[j], 8) << "parameter " << j;
  EXPECT_LT(mf_err, 1.0);  // percentage points, against the truth's model value
  EXPECT_LT(mf_err, dem_only_err);
}

TEST(MultiFidelity, ProbeDataNeedAModelWithAProbabilityLaw) {
  const auto kinetic = pm::find_model("ferrara-preti");
  std::mt19937_64 rng(1);
  const auto bed = pm::find_model("bed-shape-constant");
  auto data = sift::testing::synthesize(bed, kTruth, sift::testing::shape_series(), 3000, 1, 3);
  data.push_back(probe_of(bed, sift::testing::shape_series()[0], 1000, rng));
  EXPECT_THROW(cal::fit_model(kinetic, data, {}), sift::core::InputError);
}

}  // namespace
