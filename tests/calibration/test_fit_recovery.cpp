// Calibration recovers known parameters from noisy synthetic data within its reported intervals, its
// figures of merit behave, and the leave-one-design-out check reports every design.
#include <gtest/gtest.h>

#include <cmath>

#include "sift/calibration/efficiency_curve.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/core/errors.hpp"
#include "sift/process_models/partition.hpp"
#include "synthetic.hpp"

namespace cal = sift::calibration;
namespace pm = sift::process_models;

namespace {

struct Coverage {
  std::vector<int> covered;
  int runs = 0;
};

/// Fits `model` to data drawn at `truth` for seeds 1..n and counts, per parameter, how often the 95 %
/// interval contains the truth.
Coverage coverage(const std::string& name, const std::vector<double>& truth, const cal::FitOptions& options,
                  int seeds, double fed) {
  const auto model = pm::find_model(name);
  Coverage c;
  c.covered.assign(truth.size(), 0);
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto data = sift::testing::synthesize(model, truth, sift::testing::shape_series(), fed, 10, seed);
    const auto fit = cal::fit_model(model, data, options);
    EXPECT_TRUE(fit.identifiable) << name << " seed " << seed;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const auto& p = fit.parameters[k];
      if (p.ci_low <= truth[k] && truth[k] <= p.ci_high) ++c.covered[k];
      EXPECT_GT(p.std_error, 0.0);
    }
    ++c.runs;
  }
  return c;
}

cal::FitOptions no_loo() {
  cal::FitOptions o;
  o.leave_one_out = false;
  return o;
}

}  // namespace

// Coverage threshold: with 10 seeds, a correct 95 % interval covers the truth in >= 8 of them with
// probability 0.988 (binomial(10, 0.95)), while intervals half as wide as they should be (true coverage
// ~68 %) would pass with probability 0.38 only, and an interval that ignores the noise (coverage ~0) never.
// The seeds are fixed, so the test is deterministic; the argument says a correct implementation is not
// near the threshold by chance.
constexpr int kSeeds = 10;
constexpr int kMinCovered = 8;

TEST(FitRecovery, ShapeConstantOverallPassing) {
  // Independent binomial counts per class: the textbook weighted least squares case.
  const std::vector<double> truth = {1.4, 0.6, 140.0};
  const auto c = coverage("shape-constant", truth, no_loo(), kSeeds, 2000);
  for (std::size_t k = 0; k < truth.size(); ++k) EXPECT_GE(c.covered[k], kMinCovered) << "parameter " << k;
}

TEST(FitRecovery, ExponentDepthAlongDeck) {
  // The depth law is only weakly visible in the overall passings (all classes share n(L)); the along-deck
  // distribution shows where the attempts happen. Segments are multinomial cells, fitted as binomials.
  const std::vector<double> truth = {1.3, 160.0, 2.5};
  cal::FitOptions o = no_loo();
  o.terms.overall = false;
  o.terms.along_deck = true;
  const auto c = coverage("exponent-depth", truth, o, kSeeds, 2000);
  for (std::size_t k = 0; k < truth.size(); ++k) EXPECT_GE(c.covered[k], kMinCovered) << "parameter " << k;
}

TEST(FitRecovery, NoiseFreeDataGiveTheTruthAndPerfectFigures) {
  const auto model = pm::find_model("shape-depth");
  const std::vector<double> truth = {1.4, 0.6, 140.0, 2.0};
  // 1e9 particles per class: the rounding noise of the counts is ~3e-5 of a fraction, far below the
  // parameter sensitivity, so the estimates must land within 1 % of the truth.
  auto data = sift::testing::synthesize(model, truth, sift::testing::shape_series(), 1e9, 10, 7);
  cal::FitOptions o;
  o.terms.along_deck = true;
  const auto fit = cal::fit_model(model, data, o);
  for (std::size_t k = 0; k < truth.size(); ++k)
    EXPECT_NEAR(fit.parameters[k].value, truth[k], 0.01 * truth[k]) << k;
  EXPECT_GT(fit.r2, 0.999999);
  EXPECT_LT(fit.rmse, 1e-4);
  ASSERT_EQ(fit.leave_one_out.size(), data.size());
  for (const auto& l : fit.leave_one_out) {
    EXPECT_LT(l.rmse_percentage_points, 0.05) << l.design;
    EXPECT_EQ(l.classes.size(), 8u);
  }
  // 7 designs x 8 classes x (1 + 10 segments), less the 2 coarse classes x 7 designs x 11 that no model can
  // pass (structural zeros).
  EXPECT_EQ(fit.n_points, 7 * 6 * 11);
  EXPECT_EQ(fit.dof, fit.n_points - 4);
}

TEST(FitRecovery, AicPrefersTheGeneratingModel) {
  // Data from the shape law: the shape-blind exponent law must fit worse, by more than its saved parameter.
  const auto truth_model = pm::find_model("shape-constant");
  const auto data =
      sift::testing::synthesize(truth_model, {1.4, 0.8, 140.0}, sift::testing::shape_series(), 3000, 10, 3);
  const auto right = cal::fit_model(truth_model, data, no_loo());
  const auto wrong = cal::fit_model(pm::find_model("exponent-constant"), data, no_loo());
  EXPECT_LT(right.aic + 2.0, wrong.aic);
  EXPECT_GT(right.r2, wrong.r2);
}

TEST(FitRecovery, LeaveOneOutFlagsADesignTheModelCannotExtrapolateTo) {
  // The shape-blind law fitted on data with a strong shape effect: held-out slots are predicted worse
  // than the in-sample RMSE suggests.
  const auto data = sift::testing::synthesize(pm::find_model("shape-constant"), {1.4, 1.0, 140.0},
                                              sift::testing::shape_series(), 3000, 10, 5);
  const auto fit = cal::fit_model(pm::find_model("exponent-constant"), data, {});
  double worst = 0;
  for (const auto& l : fit.leave_one_out) worst = std::max(worst, l.rmse_percentage_points);
  EXPECT_GT(worst, 100.0 * fit.rmse);
}

TEST(FitRecovery, LeaveOneOutHoldsOutEveryReplicateOfADesign) {
  // A second seed of the square design: held out, the square must be predicted from the other six
  // designs alone, exactly as without the replicate (the refit of the same six data sets from either
  // warm start polishes to one optimum), not from its twin. The shape-blind law on data with a strong
  // shape effect makes the difference large: with the twin left in, the refit leans on the square.
  const auto truth_model = pm::find_model("shape-constant");
  const auto model = pm::find_model("exponent-constant");
  const auto series = sift::testing::shape_series();
  auto data = sift::testing::synthesize(truth_model, {1.4, 1.0, 140.0}, series, 3000, 10, 5);
  const auto single = cal::fit_model(model, data, {});
  const auto twin = sift::testing::synthesize(truth_model, {1.4, 1.0, 140.0}, {series[0]}, 3000, 10, 6);
  data.push_back(twin[0]);
  // The same deck name run at another frequency is another design, and stays in when the square is out.
  auto other = sift::testing::synthesize(truth_model, {1.4, 1.0, 140.0}, {series[0]}, 3000, 10, 7)[0];
  other.design.frequency_hz = 25.0;
  auto with_other = data;
  with_other.push_back(other);
  const auto fit = cal::fit_model(model, data, {});
  const auto fit_other = cal::fit_model(model, with_other, {});
  ASSERT_EQ(fit.leave_one_out.size(), data.size());
  ASSERT_EQ(fit_other.leave_one_out.size(), with_other.size());
  const auto& held = fit.leave_one_out.front();
  const auto& held_twin = fit.leave_one_out.back();
  EXPECT_EQ(held.design, held_twin.design);
  ASSERT_EQ(held.parameters.size(), single.leave_one_out.front().parameters.size());
  for (std::size_t k = 0; k < held.parameters.size(); ++k) {
    EXPECT_EQ(held.parameters[k], held_twin.parameters[k]) << k;  // one refit serves both seeds
    // The local polish stops at a relative change of 1e-7 per iteration: 1e-4 is far inside what the
    // twin's weight moves the parameters (more than 1 %, checked next).
    EXPECT_NEAR(held.parameters[k], single.leave_one_out.front().parameters[k],
                1e-4 * std::abs(single.leave_one_out.front().parameters[k]))
        << k;
  }
  EXPECT_NEAR(held.rmse_percentage_points, single.leave_one_out.front().rmse_percentage_points,
              1e-3 * single.leave_one_out.front().rmse_percentage_points);
  double moved = 0;
  const auto& held_other = fit_other.leave_one_out.front();
  for (std::size_t k = 0; k < held.parameters.size(); ++k)
    moved = std::max(moved, std::abs(held_other.parameters[k] / held.parameters[k] - 1.0));
  EXPECT_GT(moved, 0.01);
}

TEST(FitErrors, TooFewPointsAndKineticPAttemptAreInputErrors) {
  const auto model = pm::find_model("shape-depth");
  auto data =
      sift::testing::synthesize(model, model.defaults(), {sift::testing::shape_series()[0]}, 1000, 10, 1);
  data[0].observed.classes.resize(3);  // 3 points, 4 parameters
  EXPECT_THROW(cal::fit_model(model, data, {}), sift::core::InputError);
  cal::FitOptions o;
  o.terms.p_attempt = true;
  EXPECT_THROW(cal::fit_model(pm::find_model("ferrara-preti"), data, o), sift::core::InputError);
  EXPECT_THROW(cal::fit_model(model, {}, {}), sift::core::InputError);
}

TEST(FitPAttempt, MicroscopicProbabilitiesJoinThePassings) {
  // DEM-like attempt statistics (passes out of attempts per class, drawn from the exponent law) join the
  // overall passings: the probability law is then pinned by the microscopic data and the attempts rate
  // by the passings.
  const auto model = pm::find_model("exponent-constant");
  const std::vector<double> truth = {1.7, 120.0};
  auto data = sift::testing::synthesize(model, truth, sift::testing::shape_series(), 2000, 10, 11);
  std::mt19937_64 rng(99);
  for (auto& dd : data) {
    for (const auto& c : dd.feed.classes) {
      const double p = model.probability(dd.design, c.diameter, truth);
      std::binomial_distribution<long long> b(20000, p);
      dd.attempts.push_back({c.diameter, 20000.0, static_cast<double>(b(rng))});
    }
  }
  cal::FitOptions o = no_loo();
  o.terms.p_attempt = true;
  const auto fit = cal::fit_model(model, data, o);
  // 2000 particles and 20,000 attempts per class: both parameters are known to about 1 %; 4 standard errors
  // of slack keep the test about the estimator, not the draw.
  for (std::size_t k = 0; k < truth.size(); ++k) {
    EXPECT_NEAR(fit.parameters[k].value, truth[k], 4 * fit.parameters[k].std_error) << k;
    EXPECT_LT(fit.parameters[k].std_error, 0.03 * truth[k]) << k;
  }
}

TEST(EfficiencyCurves, WhitenAndPlittRecoverTheirParameters) {
  std::vector<double> d, e_w, e_p;
  for (double x : {1.0, 1.5, 2.0, 2.5, 2.75, 3.0, 3.25, 3.5, 4.0}) {
    d.push_back(x * 1e-3);
    e_w.push_back(pm::whiten_partition(x * 1e-3, 2.8e-3, 6.0, 0.03));
    e_p.push_back(pm::plitt_partition(x * 1e-3, 2.6e-3, 5.0));
  }
  // Exact curve values: the fits must reproduce them to optimiser tolerance (1e-4 relative is loose).
  const auto w = cal::fit_whiten(d, e_w);
  EXPECT_NEAR(w.values[0], 2.8e-3, 1e-4 * 2.8e-3);
  EXPECT_NEAR(w.values[1], 6.0, 1e-3);
  EXPECT_NEAR(w.values[2], 0.03, 1e-4);
  EXPECT_LT(w.rmse, 1e-6);
  const auto p = cal::fit_plitt(d, e_p);
  EXPECT_NEAR(p.values[0], 2.6e-3, 1e-4 * 2.6e-3);
  EXPECT_NEAR(p.values[1], 5.0, 1e-3);
}
