// Flags of parameters the data do not determine (calibration/determination.hpp), on the estimates of the
// committed aperture-shape fits, where the issue that asked for them found the cases, and in fit_to_json.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sift/calibration/determination.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/process_models/registry.hpp"

namespace {

using sift::calibration::assess_parameter;
using sift::process_models::ParameterDescriptor;

ParameterDescriptor attempts_per_m() {
  return {"attempts_per_m", "1/m", 1, 3000, 50, "", true};
}
ParameterDescriptor depth_sensitivity() {
  return {"depth_sensitivity", "-", 0, 20, 1, "", false};
}
ParameterDescriptor exponent() {
  return {"exponent", "-", 0.2, 6, 1, "", false};
}

bool has(const std::vector<std::string>& flags, const char* f) {
  return std::find(flags.begin(), flags.end(), std::string(f)) != flags.end();
}

TEST(Determination, GeometricDepthAttemptRateIsNotDetermined) {
  // data/studies/aperture-shape/fits/geometric-depth.json: 375 /m, SE 6297, 95 % [6.8e-13, 2.1e17] on
  // bounds [1, 3000]: ln width 68.3 against ln 3000 = 8.0, and an SE 17 times the value.
  const auto d =
      assess_parameter(attempts_per_m(), 375.1, 6297, 6.754534723190162e-13, 2.0834330515672842e+17);
  EXPECT_FALSE(d.determined());
  EXPECT_TRUE(has(d.flags, sift::calibration::kFlagIntervalWiderThanBounds));
  EXPECT_TRUE(has(d.flags, sift::calibration::kFlagStdErrorAboveValue));
  EXPECT_FALSE(has(d.flags, sift::calibration::kFlagAtBound));
}

TEST(Determination, DepthSensitivityAtItsLowerBound) {
  // Every committed -depth fit: depth_sensitivity 0 (the lower bound) with a symmetric interval around it.
  const auto d = assess_parameter(depth_sensitivity(), 0.0, 0.6946, -1.4060740744426845, 1.4060740744426845);
  EXPECT_FALSE(d.determined());
  EXPECT_TRUE(has(d.flags, sift::calibration::kFlagAtBound));
  EXPECT_TRUE(has(d.flags, sift::calibration::kFlagStdErrorAboveValue));
  EXPECT_FALSE(has(d.flags, sift::calibration::kFlagIntervalWiderThanBounds));  // 2.8 of a range of 20
}

TEST(Determination, WellDeterminedEstimatesCarryNoFlag) {
  // shape-constant.json: attempts_per_m 51.47 [45.6, 58.1], exponent 0.5018 [0.444, 0.560].
  EXPECT_TRUE(
      assess_parameter(attempts_per_m(), 51.47, 3.081, 45.60551774663735, 58.099574946696286).determined());
  EXPECT_TRUE(
      assess_parameter(exponent(), 0.5018, 0.02861, 0.4439071436208829, 0.5596653829493753).determined());
  // Near a bound but not at it (1e-3 of the range away): a result, not a flag.
  EXPECT_TRUE(assess_parameter(depth_sensitivity(), 0.02, 0.001, 0.018, 0.022).determined());
}

TEST(Determination, EachRuleOnItsOwn) {
  // The log-scale width is judged in ln: [2.55, 55104] spans ln 10.0 > ln 3000 = 8.0 (geometric-constant).
  EXPECT_TRUE(has(assess_parameter(attempts_per_m(), 375.1, 926.1, 2.55, 55103.7).flags,
                  sift::calibration::kFlagIntervalWiderThanBounds));
  // On a linear scale the width is judged in the value: [100, 2000] is narrower than [1, 3000].
  EXPECT_TRUE(assess_parameter({"r", "1/m", 1, 3000, 50, "", false}, 1050, 400, 100, 2000).determined());
  // At the upper bound of a log-scaled range.
  EXPECT_TRUE(
      has(assess_parameter(attempts_per_m(), 3000, 10, 2980, 3020).flags, sift::calibration::kFlagAtBound));
  // No standard error (singular Jacobian: ferrara-preti.json writes null, read as NaN).
  const auto none = assess_parameter(exponent(), 0.5254, std::nan(""), std::nan(""), std::nan(""));
  EXPECT_TRUE(has(none.flags, sift::calibration::kFlagNoInterval));
  EXPECT_EQ(none.flags.size(), 1u);
  EXPECT_EQ(sift::calibration::describe_flags({"at_bound", "interval_wider_than_bounds"}),
            "at bound, interval wider than the bounds");
  EXPECT_EQ(sift::calibration::describe_flags({}), "");
}

TEST(Determination, FitJsonCarriesTheFlagsPerParameter) {
  sift::calibration::FitResult fit;
  fit.model = "geometric-depth";
  const auto& entry = sift::process_models::find_model("geometric-depth");
  ASSERT_EQ(entry.parameters.size(), 2u);
  for (const auto& p : entry.parameters) {
    if (p.name == "attempts_per_m")
      fit.parameters.push_back({p, 375.1, 6297, 6.754534723190162e-13, 2.0834330515672842e+17});
    else
      fit.parameters.push_back({p, 0.0, 38.98, -78.85, 78.85});  // depth_sensitivity at its bound 0
  }
  const auto j = sift::calibration::fit_to_json(fit);
  for (const auto& p : entry.parameters) {
    ASSERT_TRUE(j["parameters"].contains(p.name));
    EXPECT_FALSE(j["parameters"][p.name]["determined"].get<bool>()) << p.name;
    EXPECT_FALSE(j["parameters"][p.name]["flags"].empty()) << p.name;
  }
}

}  // namespace
