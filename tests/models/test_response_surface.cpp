// The response surface in the operating variables (process_models/response_surface.hpp; docs/models.md,
// "A response surface in the operating variables") against its closed form: at the reference screen the
// hazard per metre is n_0 OA^e f^k e^(g (d / d_bar - 1)), a class passes 1 - exp(-h y) (or the gamma
// frailty's 1 - (1 + c h y)^(-1/c)) after travelling y; each operating variable moves ln h by its slope
// and the size exponent by its own; a class no hole lets through passes nothing; and a screen that does
// not vibrate, or has no feed, is refused with the field named.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/process_models/lanes.hpp"
#include "sift/process_models/registry.hpp"
#include "sift/process_models/response_surface.hpp"

namespace {

using namespace sift;
using namespace sift::process_models;
using core::units::from_deg;

constexpr double kG = 9.81;

/// The reference screen: Gamma_n = 2 at 15 deg incline, 20 Hz, 45 deg stroke, 2.31 kg/s/m.
core::ScreenDesign reference() {
  core::ScreenDesign s;
  s.incline_rad = from_deg(15);
  s.frequency_hz = 20;
  s.vibration_angle_rad = from_deg(45);
  const double w = 2 * std::numbers::pi * s.frequency_hz;
  s.amplitude = 2.0 * kG * std::cos(s.incline_rad) / (w * w * std::sin(s.vibration_angle_rad));
  return s;
}

core::Feed feed(const core::ScreenDesign& s, double kg_per_s_per_m = 2.31) {
  core::Feed f;
  for (double d : {1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 4.0, 5.0}) f.classes.push_back({d * 1e-3, 0.125});
  f.mass_rate_kg_s = kg_per_s_per_m * s.width;
  f.zone_start = 0;
  f.zone_length = 0.05;
  return f;
}

using P = ResponseSurface::Parameter;

/// Parameters with every slope set, so that a term left out of the formula shows.
std::vector<double> theta() {
  std::vector<double> p(ResponseSurface::kParameterCount);
  p[P::kRate] = 400;
  p[P::kOpenArea] = 1.3;
  p[P::kExponent] = 1.6;
  p[P::kExponentThrow] = 0.4;
  p[P::kExponentIncline] = -1.5;
  p[P::kExponentFeed] = 0.3;
  p[P::kAlong] = 0.5;
  p[P::kAlongThrow] = -0.2;
  p[P::kAcross] = -0.7;
  p[P::kAcrossThrow] = 0.3;
  p[P::kSize] = -0.8;
  p[P::kSizeFeed] = -0.4;
  p[P::kThrow] = 0.6;
  p[P::kIncline] = -2.0;
  p[P::kFrequency] = 0.5;
  p[P::kFeed] = -0.45;
  p[P::kStroke] = 0.7;
  p[P::kFrailty] = 0;
  return p;
}

double mean_diameter(const core::Feed& f) {
  double m = 0, md = 0;
  for (const auto& c : f.classes) {
    m += c.mass_fraction;
    md += c.mass_fraction * c.diameter;
  }
  return md / m;
}

// ln h of every class, by the model.
std::vector<double> log_hazard(const core::ScreenDesign& s, const core::Feed& f,
                               const std::vector<double>& p) {
  std::vector<double> out;
  for (double h : ResponseSurface::hazard_per_m(s, f, p)) out.push_back(std::log(h));
  return out;
}

}  // namespace

TEST(ResponseSurface, AtTheReferenceItIsTheWhitenWhiteClosedForm) {
  const auto s = reference();
  const auto f = feed(s);
  const auto p = theta();
  const double d_bar = mean_diameter(f);  // 2.78 mm for equal mass fractions of these sizes
  const auto r = ResponseSurface::predict(s, f, p, 12);
  ASSERT_EQ(r.classes.size(), f.classes.size());
  for (std::size_t i = 0; i < f.classes.size(); ++i) {
    const double d = f.classes[i].diameter;
    if (d >= s.aperture_x) {
      EXPECT_EQ(r.classes[i].fraction_passing, 0.0) << i;  // 4 and 5 mm on 3.5 mm holes
      continue;
    }
    const double size_factor = (1 - d / s.aperture_x) * (1 - d / s.aperture_y);
    const double h = p[P::kRate] * std::pow(s.open_area(), p[P::kOpenArea]) *
                     std::pow(size_factor, p[P::kExponent]) * std::exp(p[P::kSize] * (d / d_bar - 1));
    // The feed point is the zone's centre, 25 mm: 575 mm of travel to the discharge end; the first 50 mm
    // segment holds 25 mm of it.
    EXPECT_NEAR(r.classes[i].fraction_passing, 1 - std::exp(-h * 0.575), 1e-12) << i;
    EXPECT_NEAR(r.classes[i].along_deck_fraction[0], 1 - std::exp(-h * 0.025), 1e-12) << i;
  }
}

TEST(ResponseSurface, FrailtyIsTheGammaMixture) {
  const auto s = reference();
  const auto f = feed(s);
  auto p = theta();
  const auto h = ResponseSurface::hazard_per_m(s, f, p);
  p[P::kFrailty] = 0.35;
  const auto r = ResponseSurface::predict(s, f, p, 12);
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_NEAR(r.classes[i].fraction_passing, 1 - std::pow(1 + 0.35 * h[i] * 0.575, -1 / 0.35), 1e-12) << i;
  // and the frailty lowers the passing of every class that passes at all (Jensen: E e^(-Zh y) > e^(-h y))
  p[P::kFrailty] = 0;
  const auto r0 = ResponseSurface::predict(s, f, p, 12);
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_LT(r.classes[i].fraction_passing, r0.classes[i].fraction_passing);
}

TEST(ResponseSurface, EachOperatingVariableMovesTheHazardByItsSlope) {
  const auto ref = reference();
  const auto f_ref = feed(ref);
  const auto p = theta();
  const auto h0 = log_hazard(ref, f_ref, p);
  const double d_bar = mean_diameter(f_ref);
  auto ln_f = [&](const core::ScreenDesign& s, std::size_t i) {
    const double d = f_ref.classes[i].diameter;
    return std::log((1 - d / s.aperture_x) * (1 - d / s.aperture_y));
  };
  // Twice the feed rate: ln h moves by (b_q + k_q ln f + g_q (d / d_bar - 1)) ln 2.
  {
    const auto h = log_hazard(ref, feed(ref, 4.62), p);
    for (std::size_t i = 0; i < 5; ++i) {
      const double x = f_ref.classes[i].diameter / d_bar - 1;
      EXPECT_NEAR(h[i] - h0[i],
                  (p[P::kFeed] + p[P::kExponentFeed] * ln_f(ref, i) + p[P::kSizeFeed] * x) * std::log(2.0),
                  1e-12)
          << i;
    }
  }
  // Twice the amplitude: the throw number doubles.
  {
    auto s = ref;
    s.amplitude *= 2;
    const auto h = log_hazard(s, feed(s), p);
    for (std::size_t i = 0; i < 5; ++i)
      EXPECT_NEAR(h[i] - h0[i], (p[P::kThrow] + p[P::kExponentThrow] * ln_f(ref, i)) * std::log(2.0), 1e-12)
          << i;
  }
  // 30 Hz at the same throw number (the amplitude scaled by (20/30)^2): only the frequency's own slope.
  {
    auto s = ref;
    s.frequency_hz = 30;
    s.amplitude *= 4.0 / 9.0;
    const auto h = log_hazard(s, feed(s), p);
    for (std::size_t i = 0; i < 5; ++i)
      EXPECT_NEAR(h[i] - h0[i], p[P::kFrequency] * std::log(1.5), 1e-12) << i;
  }
  // 60 deg stroke at the same throw number: the stroke's slope per radian.
  {
    auto s = ref;
    s.vibration_angle_rad = from_deg(60);
    s.amplitude *= std::sin(from_deg(45)) / std::sin(from_deg(60));
    const auto h = log_hazard(s, feed(s), p);
    for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(h[i] - h0[i], p[P::kStroke] * from_deg(15), 1e-12) << i;
  }
  // 25 deg at the same throw number (A scaled by cos 25 / cos 15): the incline's slope on ln h and on k.
  {
    auto s = ref;
    s.incline_rad = from_deg(25);
    s.amplitude *= std::cos(from_deg(25)) / std::cos(from_deg(15));
    const double x = std::tan(from_deg(25)) - std::tan(from_deg(15));
    const auto h = log_hazard(s, feed(s), p);
    for (std::size_t i = 0; i < 5; ++i)
      EXPECT_NEAR(h[i] - h0[i], (p[P::kIncline] + p[P::kExponentIncline] * ln_f(ref, i)) * x, 1e-12) << i;
  }
}

TEST(ResponseSurface, SlotsAlongAndAcrossTheFlowHaveTheirOwnTerms) {
  const auto ref = reference();
  const auto p = theta();
  const double r = 2.0;
  // A slot twice as long along the flow, and one twice as wide across it, bars kept (the size factor of
  // either is the same: (1 - d/a)(1 - d/2a)); the open areas differ, and the OA term carries that.
  auto along = ref, across = ref;
  along.aperture_y *= r;
  across.aperture_x *= r;
  ASSERT_NEAR(along.open_area(), across.open_area(), 1e-15);  // equal bars both ways: the same open area
  for (double throw_factor : {1.0, 2.0}) {
    auto a = along, c = across;
    a.amplitude *= throw_factor;
    c.amplitude *= throw_factor;
    const auto ha = log_hazard(a, feed(a), p), hc = log_hazard(c, feed(c), p);
    const double x_g = std::log(throw_factor);
    const double o_along = (p[P::kAlong] + p[P::kAlongThrow] * x_g) * std::log(r);
    const double o_across = (p[P::kAcross] + p[P::kAcrossThrow] * x_g) * std::log(r);
    for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(ha[i] - hc[i], o_along - o_across, 1e-12) << i;
  }
}

TEST(ResponseSurface, TheExponentDoesNotGoNegative) {
  // k = k_0 + k_a x_a < 0 on a steep deck would make the near-mesh pass faster than the fine; the model
  // holds k at 0 there, so the hazard is then the same for every class (up to the size term, set to 0).
  auto s = reference();
  s.incline_rad = from_deg(30);
  s.amplitude *= std::cos(from_deg(30)) / std::cos(from_deg(15));
  auto p = theta();
  p[P::kExponentIncline] = -10;  // k = 1.6 - 10 (tan 30 - tan 15) = -2.5
  p[P::kSize] = p[P::kSizeFeed] = 0;
  const auto h = ResponseSurface::hazard_per_m(s, feed(s), p);
  for (std::size_t i = 1; i < 5; ++i) EXPECT_NEAR(h[i], h[0], 1e-12 * h[0]) << i;
}

TEST(ResponseSurface, AScreenThatDoesNotVibrateOrHasNoFeedIsRefused) {
  auto still = reference();
  still.amplitude = 0;
  const auto p = theta();
  try {
    ResponseSurface::predict(still, feed(still), p, 10);
    FAIL() << "a still deck was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("throw number"), std::string::npos) << e.what();
  }
  const auto s = reference();
  auto empty = feed(s);
  empty.mass_rate_kg_s = 0;
  try {
    ResponseSurface::predict(s, empty, p, 10);
    FAIL() << "a feed of 0 kg/s was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("feed.rate_kg_s"), std::string::npos) << e.what();
  }
}

TEST(ResponseSurface, RegisteredWithItsParameters) {
  const auto m = find_model("response-surface");
  ASSERT_EQ(m.parameters.size(), ResponseSurface::kParameterCount);
  EXPECT_EQ(m.parameters[P::kFrailty].name, "frailty");
  EXPECT_EQ(m.probability, nullptr);  // passings only: no p per attempt to compare with the DEM's
  const auto s = reference();
  const auto f = feed(s);
  const auto p = theta();
  const auto a = m.predict(s, f, p, 10), b = ResponseSurface::predict(s, f, p, 10);
  for (std::size_t i = 0; i < f.classes.size(); ++i)
    EXPECT_EQ(a.classes[i].fraction_passing, b.classes[i].fraction_passing);
}
