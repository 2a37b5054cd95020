// Recovery: noise-free synthetic passings of the aperture-shape series drawn from the lane and frailty
// models at known parameters; the fit (calibration/fit.hpp, as `sift fit` runs it) must return them.
// Follows tests/calibration/test_fit_recovery.cpp (NoiseFreeDataGiveTheTruthAndPerfectFigures).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sift/calibration/fit.hpp"
#include "synthetic.hpp"

namespace cal = sift::calibration;
namespace pm = sift::process_models;

namespace {

void expect_recovered(const std::string& name, const std::vector<double>& truth, bool along_deck,
                      double tolerance) {
  const auto model = pm::find_model(name);
  // 1e9 particles per class: the rounding of the counts is ~3e-5 of a fraction, far below what the
  // parameters move, so the estimates must land on the truth.
  const auto data = sift::testing::synthesize(model, truth, sift::testing::shape_series(), 1e9, 10, 3);
  cal::FitOptions o;
  o.leave_one_out = false;
  o.terms.along_deck = along_deck;
  const auto fit = cal::fit_model(model, data, o);
  ASSERT_EQ(fit.parameters.size(), truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k)
    EXPECT_NEAR(fit.parameters[k].value, truth[k], tolerance * std::abs(truth[k])) << name << " " << k;
  EXPECT_LT(fit.rmse, 1e-4) << name;
  EXPECT_TRUE(fit.identifiable) << name;
}

}  // namespace

// The lane model from overall passings alone, as the study fits it: the across-flow slots' bars (4.5 to
// 9 mm in this series) against the 3 mm of the others separate the lateral diffusivity from the rest.
TEST(LaneRecovery, ShapeLanesFromOverallPassings) {
  expect_recovered("shape-lanes", {0.5, 0.06, 15.0, 1.6e-4}, false, 0.01);
}

TEST(LaneRecovery, ShapeLanesFrailtyFromTheAlongDeckDistribution) {
  expect_recovered("shape-lanes-frailty", {0.5, 0.06, 15.0, 1.6e-4, 0.4}, true, 0.02);
}

TEST(LaneRecovery, ShapeConstantFrailtyFromTheAlongDeckDistribution) {
  expect_recovered("shape-constant-frailty", {1.0, 0.3, 100.0, 0.5}, true, 0.01);
}
