// Lanes along the flow and the hazard falling with the attempt number (process_models/lanes.hpp,
// docs/models.md "Lanes along the flow"): the closed forms against the ODE they solve, their limits
// (fast mixing, no blocked band, no spread: Whiten & White), and the physical claims (across-flow slots
// with wide bars lose fines; the hazard per attempt falls when rates are spread).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sift/process_models/lanes.hpp"
#include "sift/process_models/registry.hpp"
#include "sift/process_models/screen_models.hpp"

namespace pm = sift::process_models;
using sift::core::Feed;
using sift::core::ScreenDesign;

namespace {

Feed feed8() {
  Feed f;
  for (double d : {1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 4.0, 5.0}) f.classes.push_back({d * 1e-3, 0.125});
  return f;
}

ScreenDesign design(double ax_mm, double ay_mm, double bx_mm, double by_mm) {
  ScreenDesign s;
  s.aperture_x = ax_mm * 1e-3;
  s.aperture_y = ay_mm * 1e-3;
  s.bar_x = bx_mm * 1e-3;
  s.bar_y = by_mm * 1e-3;
  s.length = 0.6;
  return s;
}

// The aperture-shape study's decks (docs/study-aperture-shape.md): square, and 14 mm slots along and
// across the flow at the same open area.
const ScreenDesign kBase = design(3.5, 3.5, 3, 3), kAy14 = design(3.5, 14, 3, 12),
                   kAx14 = design(14, 3.5, 12, 3);

/// RK4 on dS_A/dy = -(h + ka) S_A + kb S_B, dS_B/dy = ka S_A - kb S_B (the two-state lane model).
double lane_rk4(double hazard, const pm::LaneGeometry& g, double diffusivity, double y) {
  const double fa = g.passable_fraction, fb = 1 - fa;
  const double h = hazard / fa, kb = 12 * diffusivity / (g.blocked_width * g.blocked_width),
               ka = kb * fb / fa;
  double a = fa, b = fb;
  const int n = 20000;
  const double dy = y / n;
  auto fa_ = [&](double sa, double sb) { return -(h + ka) * sa + kb * sb; };
  auto fb_ = [&](double sa, double sb) { return ka * sa - kb * sb; };
  for (int i = 0; i < n; ++i) {
    const double k1a = fa_(a, b), k1b = fb_(a, b);
    const double k2a = fa_(a + 0.5 * dy * k1a, b + 0.5 * dy * k1b),
                 k2b = fb_(a + 0.5 * dy * k1a, b + 0.5 * dy * k1b);
    const double k3a = fa_(a + 0.5 * dy * k2a, b + 0.5 * dy * k2b),
                 k3b = fb_(a + 0.5 * dy * k2a, b + 0.5 * dy * k2b);
    const double k4a = fa_(a + dy * k3a, b + dy * k3b), k4b = fb_(a + dy * k3a, b + dy * k3b);
    a += dy / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
    b += dy / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
  }
  return a + b;
}

}  // namespace

TEST(LaneGeometry, BandsFromTheDeck) {
  // ax14: pitch 26 mm across; a 1 mm sphere fits in 13 mm of it, the blocked band is 12 + 1 mm.
  const auto g = pm::lane_geometry(kAx14, 1e-3);
  EXPECT_NEAR(g.passable_fraction, 13.0 / 26.0, 1e-15);
  EXPECT_NEAR(g.blocked_width, 13e-3, 1e-15);
  // A sphere wider than the aperture across has no passable band.
  EXPECT_EQ(pm::lane_geometry(kBase, 3.6e-3).passable_fraction, 0.0);
}

TEST(LaneSurvival, MatchesTheTwoStateOdeByRk4) {
  for (const auto& [h, d, diff] : std::vector<std::tuple<double, double, double>>{
           {20.0, 1e-3, 1e-4}, {2.0, 3e-3, 3e-5}, {0.3, 2.5e-3, 1e-3}, {60.0, 1.5e-3, 1e-6}}) {
    for (const auto& s : {kBase, kAx14}) {
      const auto g = pm::lane_geometry(s, d);
      for (double y : {0.05, 0.3, 0.57})
        EXPECT_NEAR(pm::lane_survival(h, g, diff, 0.0, y), lane_rk4(h, g, diff, y), 1e-9)
            << h << " " << d << " " << diff << " " << y;
    }
  }
}

TEST(LaneSurvival, FastMixingAndNoBlockedBandGiveWhitenAndWhite) {
  const double h = 7.0, y = 0.57;
  const auto g = pm::lane_geometry(kAx14, 2e-3);
  EXPECT_NEAR(pm::lane_survival(h, g, 1e6, 0.0, y), std::exp(-h * y), 1e-9);
  pm::LaneGeometry thin = g;
  thin.blocked_width = 1e-9;  // b_x + d -> 0
  EXPECT_NEAR(pm::lane_survival(h, thin, 1e-4, 0.0, y), std::exp(-h * y), 1e-9);
  // Slow mixing: the blocked band keeps its particles, about f_B of them survive a strong hazard.
  EXPECT_NEAR(pm::lane_survival(1e4, g, 1e-12, 0.0, y), 1.0 - g.passable_fraction, 1e-6);
}

TEST(LaneSurvival, BoundedAndMonotoneInDistanceAndHazard) {
  const auto g = pm::lane_geometry(kAx14, 1.5e-3);
  for (double c : {0.0, 0.5, 3.0}) {
    double prev_y = 1.0;
    for (int k = 0; k <= 60; ++k) {
      const double s = pm::lane_survival(10.0, g, 1e-4, c, 0.01 * k);
      EXPECT_GE(s, 0.0);
      EXPECT_LE(s, prev_y + 1e-15) << "c " << c << " y " << 0.01 * k;
      prev_y = s;
    }
    double prev_h = 1.0;
    for (double h : {0.0, 0.1, 1.0, 10.0, 100.0, 1e4}) {
      const double s = pm::lane_survival(h, g, 1e-4, c, 0.5);
      EXPECT_LE(s, prev_h + 1e-15) << "c " << c << " h " << h;
      prev_h = s;
    }
  }
}

TEST(Frailty, ZeroSpreadIsWhitenAndWhiteAndTheHazardFalls) {
  const double h = 5.0;
  EXPECT_EQ(pm::frailty_survival(h, 0.0, 0.4), std::exp(-h * 0.4));
  EXPECT_NEAR(pm::frailty_survival(h, 1e-9, 0.4), std::exp(-h * 0.4), 1e-8);
  // (1 + c H y)^(-1/c) by hand.
  EXPECT_NEAR(pm::frailty_survival(h, 0.5, 0.4), std::pow(1 + 0.5 * 5 * 0.4, -2.0), 1e-15);
  // The hazard per metre -d ln S / dy = H / (1 + c H y) falls along the deck (with the attempt number).
  double prev = INFINITY;
  for (int k = 0; k < 50; ++k) {
    const double y = 0.02 * k, dy = 1e-6;
    const double hz =
        (std::log(pm::frailty_survival(h, 0.8, y)) - std::log(pm::frailty_survival(h, 0.8, y + dy))) / dy;
    EXPECT_LT(hz, prev);
    EXPECT_NEAR(hz, h / (1 + 0.8 * h * y), 1e-4);
    prev = hz;
  }
}

TEST(Frailty, LaneSurvivalIsTheGammaMixtureOfTheHomogeneousOne) {
  // S_c(y) = int S_0(a y) g(a) da, g the Gamma density of mean 1 and variance c = 0.5 (shape 2, rate 2).
  const auto g = pm::lane_geometry(kAx14, 2e-3);
  const double h = 8.0, diff = 5e-5, y = 0.57, c = 0.5;
  const int n = 200000;
  const double amax = 40.0, da = amax / n;
  double integral = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double a = i * da;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);  // Simpson
    integral += w * pm::lane_survival(h, g, diff, 0.0, a * y) * 4.0 * a * std::exp(-2.0 * a);
  }
  integral *= da / 3.0;
  EXPECT_NEAR(pm::lane_survival(h, g, diff, c, y), integral, 1e-8);
}

TEST(LaneModels, NoLanesAndNoSpreadReproduceShapeConstant) {
  const auto old_law = pm::find_model("shape-constant");
  const auto frail = pm::find_model("shape-constant-frailty");
  const auto landing = pm::find_model("shape-landing-lanes");
  const std::vector<double> theta = {0.5, 0.15, 50.0};
  for (const auto& s : {kBase, kAy14, kAx14}) {
    const auto ref = old_law.predict(s, feed8(), theta, 10);
    const auto f0 = frail.predict(s, feed8(), std::vector<double>{0.5, 0.15, 50.0, 0.0}, 10);
    const auto mixed =
        landing.predict(s, feed8(), std::vector<double>{0.5, 0.15, 50.0, 0.1}, 10);  // D at its upper bound
    for (std::size_t i = 0; i < ref.classes.size(); ++i) {
      EXPECT_NEAR(f0.classes[i].fraction_passing, ref.classes[i].fraction_passing, 1e-14);
      EXPECT_NEAR(mixed.classes[i].fraction_passing, ref.classes[i].fraction_passing, 2e-4) << i;
      for (std::size_t k = 0; k < 10; ++k)
        EXPECT_NEAR(f0.classes[i].along_deck_fraction[k], ref.classes[i].along_deck_fraction[k], 1e-14);
    }
  }
  // b_x -> 0: the blocked band shrinks to the sphere's own d, and the lane model approaches the old law,
  // closer the narrower the bar.
  double prev = INFINITY;
  for (double bx_mm : {12.0, 6.0, 3.0, 1.0, 0.0}) {
    const auto s = design(14, 3.5, bx_mm, 3);
    const double ref = old_law.predict(s, feed8(), theta, 1).classes[1].fraction_passing;
    const double lane = landing.predict(s, feed8(), std::vector<double>{0.5, 0.15, 50.0, 1e-4}, 1)
                            .classes[1]
                            .fraction_passing;
    const double gap = std::abs(lane - ref);
    EXPECT_LT(gap, prev) << bx_mm;
    prev = gap;
  }
  EXPECT_LT(prev, 1e-6);
}

TEST(LaneModels, PassingsAreProbabilitiesFallingWithSize) {
  for (const char* name :
       {"shape-lanes", "shape-lanes-frailty", "shape-landing-lanes", "shape-constant-frailty"}) {
    const auto m = pm::find_model(name);
    auto theta = m.defaults();
    for (const auto& s : {kBase, kAy14, kAx14, design(10.5, 3.5, 9, 3)}) {
      const auto r = m.predict(s, feed8(), theta, 10);
      double prev = 1.0;
      for (const auto& c : r.classes) {
        EXPECT_GE(c.fraction_passing, 0.0) << name;
        EXPECT_LE(c.fraction_passing, prev + 1e-15) << name;
        prev = c.fraction_passing;
      }
      // A fine sweep of d: the passing never rises with size.
      double prev_p = 1.0;
      for (int k = 1; k <= 70; ++k) {
        Feed f;
        f.classes.push_back({0.05e-3 * k, 1.0});
        const double p = m.predict(s, f, theta, 1).classes[0].fraction_passing;
        EXPECT_LE(p, prev_p + 1e-14) << name << " d " << 0.05 * k;
        EXPECT_GE(p, 0.0);
        prev_p = p;
      }
    }
  }
}

TEST(LaneModels, WideBarsAcrossTheFlowLoseFines) {
  // The same parameters: fines pass almost whole on the along-flow slot (3 mm lanes) and lose a share
  // on the across-flow slot (12 mm lanes). With no shape sensitivity (s = 0) the old law cannot tell
  // the two slots apart at all (same open area, same size factor); the lanes alone can.
  const auto m = pm::find_model("shape-lanes");
  const std::vector<double> theta = {0.5, 0.0, 15.0, 1.6e-4};
  const double ay = m.predict(kAy14, feed8(), theta, 1).classes[0].fraction_passing;
  const double ax = m.predict(kAx14, feed8(), theta, 1).classes[0].fraction_passing;
  EXPECT_GT(ay, 0.9999);
  EXPECT_LT(ax, 0.999);
  EXPECT_GT(ax, 0.98);
  const auto old_law = pm::find_model("shape-constant");
  const std::vector<double> old_theta = {0.5, 0.0, 50.0};
  EXPECT_EQ(old_law.predict(kAx14, feed8(), old_theta, 1).classes[0].fraction_passing,
            old_law.predict(kAy14, feed8(), old_theta, 1).classes[0].fraction_passing);
}
