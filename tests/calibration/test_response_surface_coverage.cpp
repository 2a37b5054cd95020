// The response surface's parameter intervals (process_models/response_surface.hpp; docs/models.md, "A
// response surface in the operating variables") cover the truth they were drawn from as often as they
// claim: synthetic passings with binomial counting noise over designs run differently, fitted as `sift
// fit` fits them. The generic coverage tests are tests/calibration/test_fit_recovery.cpp's; this one
// checks the 18-parameter surface, whose k = max(0, ...) and log-scale rate are where an interval from
// the local curvature could go wrong. About 25 s in Release: labelled heavy (not in the sanitizer builds).
#include <gtest/gtest.h>

#include <vector>

#include "sift/calibration/fit.hpp"
#include "synthetic.hpp"

namespace cal = sift::calibration;
namespace pm = sift::process_models;

namespace {

// With 10 seeds a correct 95 % interval covers the truth in >= 8 of them with probability 0.988
// (binomial(10, 0.95)); one of half the right width (~68 % coverage) passes with probability 0.38, and
// all 18 parameters must pass. The seeds are fixed: the test is deterministic.
constexpr int kSeeds = 10;
constexpr int kMinCovered = 8;

}  // namespace

TEST(ResponseSurfaceCoverage, OverOperatingDesigns) {
  // The 18 parameters of the response surface (docs/models.md) at about the values the 36 DEM data sets
  // give, with a frailty of 0.3 (the fitted 0.02 sits on its bound, where no interval is symmetric), drawn
  // on 24 designs run differently and the aperture-shape series: 2000 particles per class, as the
  // DEM's classes have. The intervals are those `sift fit` prints.
  const std::vector<double> truth = {57,    1.57,  0.52, 0.24,  1.04,  0.1,  0.30,  0.05,  -0.04,
                                     -0.05, -0.85, -0.1, -0.59, -2.47, 0.74, -0.09, -0.03, 0.3};
  const auto model = pm::find_model("response-surface");
  auto designs = sift::testing::operating_series(6, 7);
  for (auto& s : sift::testing::shape_series()) {
    auto f = sift::testing::feed8();
    f.mass_rate_kg_s = 2.31 * s.width;
    designs.push_back({s, f});
  }
  std::vector<int> covered(truth.size(), 0);
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto data = sift::testing::synthesize(model, truth, designs, 2000, 10, seed);
    cal::FitOptions o;
    o.leave_one_out = false;
    const auto fit = cal::fit_model(model, data, o);
    EXPECT_TRUE(fit.identifiable) << "seed " << seed;
    for (std::size_t k = 0; k < truth.size(); ++k)
      covered[k] += fit.parameters[k].ci_low <= truth[k] && truth[k] <= fit.parameters[k].ci_high;
  }
  for (std::size_t k = 0; k < truth.size(); ++k)
    EXPECT_GE(covered[k], kMinCovered) << model.parameters[k].name;
}
