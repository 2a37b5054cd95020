// Screen models: closed forms and limits, and the exact (Newton-inverted) bed-depth and crowding laws
// against a brute-force integration of the ODEs they stand for.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "sift/core/errors.hpp"
#include "sift/process_models/registry.hpp"
#include "sift/process_models/screen_models.hpp"

namespace pm = sift::process_models;
using sift::core::Feed;
using sift::core::ScreenDesign;

namespace {

Feed feed8() {
  Feed f;
  for (double d : {1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 3.5, 4.0}) f.classes.push_back({d * 1e-3, 0.125});
  f.zone_start = 0.0;
  f.zone_length = 0.05;
  return f;
}

ScreenDesign base() {
  return ScreenDesign{};
}  // 3.5 x 3.5 mm apertures, 3 mm bars, 600 mm deck

constexpr double kFeedPoint = 0.025;  // centre of the 50 mm feed zone

/// RK4 on dn/dy = f(n): the brute-force reference for the separable laws.
template <class F>
double rk4(F f, double y_end, int steps) {
  double n = 0.0;
  const double h = y_end / steps;
  for (int s = 0; s < steps; ++s) {
    const double k1 = f(n), k2 = f(n + 0.5 * h * k1), k3 = f(n + 0.5 * h * k2), k4 = f(n + h * k3);
    n += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return n;
}

}  // namespace

TEST(WhitenWhite, ConstantAttemptsHandValue) {
  using M = pm::WhitenWhite<pm::GeometricProbability, pm::ConstantAttempts>;
  const double lambda = 100.0;
  const auto r = M::predict(base(), feed8(), {&lambda, 1}, 10);
  ASSERT_EQ(r.classes.size(), 8u);
  // d = 2 mm: p = 2.25 / 42.25, n = 100 (0.6 - 0.025) = 57.5 attempts.
  const double p = 2.25 / 42.25;
  EXPECT_NEAR(r.classes[2].fraction_passing, 1.0 - std::pow(1.0 - p, 57.5), 1e-12);
  // First segment [0, 60 mm]: 35 mm of travel past the feed point.
  EXPECT_NEAR(r.classes[2].along_deck_fraction[0], 1.0 - std::pow(1.0 - p, 3.5), 1e-12);
  EXPECT_EQ(r.classes[6].fraction_passing, 0.0);  // d = a
  EXPECT_EQ(r.classes[7].fraction_passing, 0.0);  // d > a
}

TEST(WhitenWhite, DepthLawReducesToConstantWithoutSensitivity) {
  using C = pm::WhitenWhite<pm::ExponentProbability, pm::ConstantAttempts>;
  using D = pm::WhitenWhite<pm::ExponentProbability, pm::DepthAttempts>;
  const double c_params[2] = {1.3, 120.0}, d_params[3] = {1.3, 120.0, 0.0};
  const auto rc = C::predict(base(), feed8(), c_params, 10), rd = D::predict(base(), feed8(), d_params, 10);
  for (std::size_t i = 0; i < rc.classes.size(); ++i)
    EXPECT_NEAR(rc.classes[i].fraction_passing, rd.classes[i].fraction_passing, 1e-12);
}

TEST(WhitenWhite, DepthLawMatchesIntegratedOde) {
  const auto feed = feed8();
  const auto s = base();
  std::vector<double> p, w;
  for (const auto& c : feed.classes) {
    p.push_back(pm::GeometricProbability::probability(s, c.diameter, {}));
    w.push_back(c.mass_fraction);
  }
  const double lambda = 150.0, beta = 3.0;
  const std::vector<double> y = {0.0, 0.01, 0.1, 0.3, 0.575};
  std::vector<double> n(y.size());
  const double params[2] = {lambda, beta};
  pm::DepthAttempts::attempts({y, p, w}, params, n);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double ref = rk4(
        [&](double nn) {
          double m = 0;
          for (std::size_t i = 0; i < p.size(); ++i) m += w[i] * std::pow(1 - p[i], nn);
          return lambda / (1 + beta * m);
        },
        y[k], 4000);
    // RK4 with 4000 steps on a smooth right-hand side is accurate to ~1e-12 relative; 1e-9 leaves margin.
    EXPECT_NEAR(n[k], ref, 1e-9 * (1 + ref)) << "y = " << y[k];
  }
  // A deep bed slows the attempts: fewer than the thin-bed rate would give, more than the deepest bed.
  EXPECT_LT(n.back(), lambda * y.back());
  EXPECT_GT(n.back(), lambda * y.back() / (1 + beta));
}

TEST(FerraraPreti, SeparatedEverywhereIsFirstOrder) {
  // phi = 1: the bed is never crowded, so x_i = exp(-kappa p_i y).
  const double params[3] = {80.0, 1.0, 1.0};
  const auto r = pm::FerraraPreti::predict(base(), feed8(), params, 10);
  const double p = 2.25 / 42.25;
  EXPECT_NEAR(r.classes[2].fraction_passing, 1.0 - std::exp(-80.0 * p * 0.575), 1e-12);
}

TEST(FerraraPreti, CrowdedRegimeMatchesIntegratedOde) {
  const auto feed = feed8();
  const auto s = base();
  const double kappa = 60.0, n_exp = 1.2, phi = 0.6;
  const double params[3] = {kappa, n_exp, phi};
  const auto r = pm::FerraraPreti::predict(s, feed, params, 10);
  // Brute force: explicit RK4 on the class system dx_i/dy = -kappa p_i x_i / max(m, phi).
  const std::size_t nc = feed.classes.size();
  std::vector<double> c(nc), x(nc, 1.0);
  for (std::size_t i = 0; i < nc; ++i)
    c[i] = kappa * pm::ExponentProbability::probability(s, feed.classes[i].diameter, {&n_exp, 1});
  auto rhs = [&](const std::vector<double>& xs) {
    double m = 0;
    for (std::size_t i = 0; i < nc; ++i) m += feed.classes[i].mass_fraction * xs[i];
    std::vector<double> d(nc);
    for (std::size_t i = 0; i < nc; ++i) d[i] = -c[i] * xs[i] / std::max(m, phi);
    return d;
  };
  const int steps = 20000;
  const double h = (s.length - kFeedPoint) / steps;
  for (int k = 0; k < steps; ++k) {
    auto k1 = rhs(x);
    std::vector<double> t(nc);
    for (std::size_t i = 0; i < nc; ++i) t[i] = x[i] + 0.5 * h * k1[i];
    auto k2 = rhs(t);
    for (std::size_t i = 0; i < nc; ++i) t[i] = x[i] + 0.5 * h * k2[i];
    auto k3 = rhs(t);
    for (std::size_t i = 0; i < nc; ++i) t[i] = x[i] + h * k3[i];
    auto k4 = rhs(t);
    for (std::size_t i = 0; i < nc; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  // The max() kink at the regime change limits RK4 to first order over one step there: error ~ h ~ 3e-5.
  for (std::size_t i = 0; i < nc; ++i) EXPECT_NEAR(r.classes[i].fraction_passing, 1.0 - x[i], 1e-5) << i;
  // The load does fall below phi on this deck (else the test would not reach the separated regime).
  double m = 0;
  for (std::size_t i = 0; i < nc; ++i) m += feed.classes[i].mass_fraction * x[i];
  EXPECT_LT(m, phi);
}

TEST(SubasingheKelly, ConjugateRateClosedFormAndLimits) {
  const double y = 0.4;
  // Hand value: k_s = 5, k_p = 2 /m: P = 1 - (2 e^{-2} - 5 e^{-0.8}) / (2 - 5).
  EXPECT_NEAR(pm::SubasingheKelly::passed_fraction(5, 2, y),
              1 - (2 * std::exp(-2.0) - 5 * std::exp(-0.8)) / -3.0, 1e-14);
  // Equal rates: P = 1 - e^{-k y}(1 + k y); the near-equal branch must join it smoothly.
  const double k = 3.0;
  const double equal = 1 - std::exp(-k * y) * (1 + k * y);
  EXPECT_NEAR(pm::SubasingheKelly::passed_fraction(k, k, y), equal, 1e-14);
  EXPECT_NEAR(pm::SubasingheKelly::passed_fraction(k, k * (1 + 1e-9), y), equal, 1e-9);
  EXPECT_NEAR(pm::SubasingheKelly::passed_fraction(k, k * (1 + 1e-6), y), equal, 1e-6);
  // Instant stratification leaves first-order passage.
  EXPECT_NEAR(pm::SubasingheKelly::passed_fraction(1e6, 2.0, y), -std::expm1(-0.8), 1e-5);
  EXPECT_EQ(pm::SubasingheKelly::passed_fraction(5, 0, y), 0.0);
}

/// feed8 at the study's 2.31 kg/s per metre of the 65 mm deck: the models of how the screen is run take
/// the feed rate per width (the response surface its logarithm).
Feed fed8() {
  auto f = feed8();
  f.mass_rate_kg_s = 0.15;
  return f;
}

TEST(AllModels, PassingsAreConsistent) {
  const auto feed = fed8();
  for (const auto& m : pm::model_registry()) {
    ASSERT_EQ(m.defaults().size(), m.parameters.size());
    for (const auto& p : m.parameters) {
      EXPECT_LE(p.lower, p.default_value) << m.name << "." << p.name;
      EXPECT_GE(p.upper, p.default_value) << m.name << "." << p.name;
      EXPECT_TRUE(!p.log_scale || p.lower > 0) << m.name << "." << p.name;
    }
    for (const auto& s : {base(), [] {
                            ScreenDesign d;
                            d.aperture_y = 7e-3;
                            d.bar_y = 4.43e-3;
                            return d;
                          }()}) {
      const auto r = m.predict(s, feed, m.defaults(), 12);
      ASSERT_EQ(r.classes.size(), feed.classes.size()) << m.name;
      double prev = 1.0;
      for (const auto& c : r.classes) {
        EXPECT_GE(c.fraction_passing, 0.0) << m.name;
        EXPECT_LE(c.fraction_passing, prev + 1e-12) << m.name << ": finer classes pass at least as well";
        prev = c.fraction_passing;
        ASSERT_EQ(c.along_deck_fraction.size(), 12u);
        double sum = 0;
        for (double f : c.along_deck_fraction) {
          EXPECT_GE(f, -1e-15) << m.name;
          sum += f;
        }
        EXPECT_NEAR(sum, c.fraction_passing, 1e-12) << m.name;
        if (c.diameter >= std::min(s.aperture_x, s.aperture_y)) {
          EXPECT_EQ(c.fraction_passing, 0.0) << m.name;
        }
      }
      EXPECT_GT(r.classes[0].fraction_passing, 0.5) << m.name << ": fines pass at the defaults";
    }
  }
}

TEST(AllModels, LongerDeckPassesMore) {
  const auto feed = fed8();
  for (const auto& m : pm::model_registry()) {
    ScreenDesign short_deck = base(), long_deck = base();
    short_deck.length = 0.3;
    long_deck.length = 1.2;
    const auto a = m.predict(short_deck, feed, m.defaults(), 5),
               b = m.predict(long_deck, feed, m.defaults(), 5);
    for (std::size_t i = 0; i < feed.classes.size(); ++i) {
      // Classes that pass at all pass more on the longer deck (the rest stay at exactly 0).
      if (a.classes[i].fraction_passing > 0) {
        EXPECT_GT(b.classes[i].fraction_passing, a.classes[i].fraction_passing) << m.name;
      } else {
        EXPECT_EQ(b.classes[i].fraction_passing, 0.0) << m.name;
      }
    }
    EXPECT_GT(a.classes[3].fraction_passing, 0.0) << m.name;
  }
}

TEST(ModelInput, BadInputIsNamed) {
  const auto m = pm::find_model("geometric-constant");
  Feed empty;
  EXPECT_THROW(m.predict(base(), empty, m.defaults(), 10), sift::core::InputError);
  EXPECT_THROW(m.predict(base(), feed8(), m.defaults(), 0), sift::core::InputError);
  auto bad = feed8();
  bad.classes[1].diameter = -1;
  try {
    m.predict(base(), bad, m.defaults(), 10);
    FAIL();
  } catch (const sift::core::InputError& e) {
    EXPECT_EQ(e.field(), "feed.diameters[1]");
  }
}
