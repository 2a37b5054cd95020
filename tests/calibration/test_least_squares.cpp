// The bounded least-squares engine against problems with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sift/calibration/least_squares.hpp"

namespace cal = sift::calibration;

TEST(LeastSquares, StraightLineMatchesOrdinaryLeastSquares) {
  // y = 2 + 0.5 x with fixed pseudo-noise; the OLS solution and its standard errors are closed-form.
  const std::vector<double> x = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  const std::vector<double> noise = {0.1, -0.2, 0.05, 0.15, -0.1, 0.0, 0.2, -0.15, 0.05, -0.05};
  std::vector<double> y;
  for (std::size_t i = 0; i < x.size(); ++i) y.push_back(2 + 0.5 * x[i] + noise[i]);
  const cal::ResidualFn rf = [&](std::span<const double> t, std::vector<double>& r) {
    r.resize(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) r[i] = t[0] + t[1] * x[i] - y[i];
  };
  const std::vector<cal::Bound> b = {{-10, 10, false}, {-5, 5, false}};
  const auto sol = cal::solve(b, rf, std::vector<double>{0, 0}, {});
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), icpt = (sy - slope * sx) / n;
  // The local polish stops at xtol 1e-9 of a box of width 10-20: 1e-7 absolute is well inside.
  EXPECT_NEAR(sol.theta[0], icpt, 1e-7);
  EXPECT_NEAR(sol.theta[1], slope, 1e-7);
  const auto u = cal::estimate_uncertainty(b, rf, sol.theta);
  double ssr = 0;
  for (std::size_t i = 0; i < x.size(); ++i) ssr += std::pow(icpt + slope * x[i] - y[i], 2);
  const double s2 = ssr / (n - 2), sxx_c = sxx - sx * sx / n;
  EXPECT_EQ(u.dof, 8);
  // The Jacobian of a linear model is exact under central differences: agreement to round-off.
  EXPECT_NEAR(u.std_error[1], std::sqrt(s2 / sxx_c), 1e-8);
  EXPECT_NEAR(u.std_error[0], std::sqrt(s2 * (1 / n + sx * sx / n / n / sxx_c)), 1e-8);
}

TEST(LeastSquares, FindsTheGlobalMinimumOfAMultimodalProblem) {
  // r = (t - 2)(1.5 + sin 6t) vanishes only at t = 2, but r^2 has further local minima in [0, 3] where
  // the wiggle of the factor outweighs the distance. Started in another basin, the global stage must still
  // find t = 2 (and the polish refine it); the second, log-scaled parameter is a plain quadratic.
  const cal::ResidualFn rf = [](std::span<const double> t, std::vector<double>& r) {
    r.assign(2, 0.0);
    r[0] = (t[0] - 2.0) * (1.5 + std::sin(6 * t[0]));
    r[1] = 0.1 * (t[1] - 0.5);
  };
  const std::vector<cal::Bound> b = {{0, 3, false}, {0.01, 10, true}};
  const auto sol = cal::solve(b, rf, std::vector<double>{0.2, 5.0}, {});
  EXPECT_NEAR(sol.theta[0], 2.0, 1e-6);
  EXPECT_NEAR(sol.theta[1], 0.5, 1e-6);
}

TEST(LeastSquares, RankDeficientJacobianIsReported) {
  // Only the sum of the parameters is determined.
  const cal::ResidualFn rf = [](std::span<const double> t, std::vector<double>& r) {
    r = {t[0] + t[1] - 1.0, 2 * (t[0] + t[1]) - 2.1, t[0] + t[1] - 0.95};
  };
  const std::vector<cal::Bound> b = {{0, 1, false}, {0, 1, false}};
  const auto u = cal::estimate_uncertainty(b, rf, std::vector<double>{0.5, 0.5});
  EXPECT_FALSE(u.identifiable);
  EXPECT_TRUE(std::isnan(u.std_error[0]));
}

TEST(LeastSquares, StudentMultiplierFromGsl) {
  // Table values: t_{0.975, 10} = 2.228139, t_{0.975, 1} = 12.706205.
  EXPECT_NEAR(cal::t_multiplier(0.95, 10), 2.228139, 1e-6);
  EXPECT_NEAR(cal::t_multiplier(0.95, 1), 12.706205, 1e-6);
  EXPECT_TRUE(std::isnan(cal::t_multiplier(0.95, 0)));
}
