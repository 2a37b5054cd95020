// The conveying law and the conveyed-bed screen model (process_models/conveying.hpp, conveyed_screen.hpp;
// docs/models.md, "Operating conditions") against closed forms: a deck that does not vibrate is an
// inclined plane (a point mass slides with a = g (sin a - mu cos a) when tan a > mu, and stays put when
// not); the throw number is A w^2 sin(beta) / (g cos(alpha)); a thin bed attempts kappa f / v times per
// metre; and the model's passings respond to feed rate, stroke and incline in the directions a screening
// engineer expects.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sift/core/units.hpp"
#include "sift/process_models/conveyed_screen.hpp"
#include "sift/process_models/conveying.hpp"
#include "sift/process_models/probability.hpp"
#include "sift/process_models/registry.hpp"

namespace {

using namespace sift;
using namespace sift::process_models;

core::ScreenDesign base() {
  core::ScreenDesign s;
  s.incline_rad = core::units::from_deg(15);
  s.amplitude = 1e-3;
  s.frequency_hz = 20;
  s.vibration_angle_rad = core::units::from_deg(45);
  return s;
}

core::Feed feed(double rate) {
  core::Feed f;
  for (double d : {1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 4.0, 5.0}) f.classes.push_back({d * 1e-3, 0.125});
  f.mass_rate_kg_s = rate;
  f.zone_start = 0;
  f.zone_length = 0.06;
  return f;
}

TEST(Conveying, ThrowNumberIsTheClosedForm) {
  const auto s = base();
  const double w = 2 * std::numbers::pi * 20;
  EXPECT_NEAR(normal_throw_number(s),
              1e-3 * w * w * std::sin(std::numbers::pi / 4) / (9.81 * std::cos(s.incline_rad)), 1e-12);
  EXPECT_NEAR(normal_throw_number(s), 1.18, 0.01);  // the base case's, docs/study-operating-space.md
}

TEST(Conveying, AStillDeckIsAnInclinedPlane) {
  auto s = base();
  s.amplitude = 0;
  s.incline_rad = core::units::from_deg(30);
  const double mu = 0.3, a = 9.81 * (std::sin(s.incline_rad) - mu * std::cos(s.incline_rad));
  const std::vector<double> at = {0.1, 0.3, 0.57};
  const auto path = convey(s, mu, at);
  for (std::size_t k = 0; k < at.size(); ++k)
    // Semi-implicit Euler on a constant acceleration is late by about one step, dt = 1 / (128 f) = 0.4 ms:
    // 0.5 % of the shortest time here (0.29 s).
    EXPECT_NEAR(path.arrival_time_s[k], std::sqrt(2 * at[k] / a), 0.005 * std::sqrt(2 * at[k] / a)) << k;
  EXPECT_EQ(path.flight_fraction, 0.0);
  // tan(15 deg) = 0.27 < 0.3: friction holds it.
  s.incline_rad = core::units::from_deg(15);
  EXPECT_TRUE(std::isinf(convey(s, mu, at, 5.0).arrival_time_s[0]));
}

TEST(Conveying, SlipIsTheDistanceSlidRelativeToThePlate) {
  // A still deck steep enough to slide on: the mass slides all the way, one metre of slip per metre.
  auto s = base();
  s.amplitude = 0;
  s.incline_rad = core::units::from_deg(30);
  const std::vector<double> at = {0.6};
  const auto slide = convey(s, 0.3, at);
  ASSERT_GT(slide.cycle_speed_m_s, 0.0);
  // the trapezoid against the semi-implicit step: half a step's travel apart at the end, 1e-4 here
  EXPECT_NEAR(slide.slip_speed_m_s / slide.cycle_speed_m_s, 1.0, 1e-3);
  // A level deck vibrating along its normal, below and above a throw number of 1: the mass rides or hops
  // in place and never slides.
  for (double amplitude : {0.3e-3, 2e-3}) {
    auto level = base();
    level.incline_rad = 0;
    level.vibration_angle_rad = core::units::from_deg(90);
    level.amplitude = amplitude;
    const auto hop = convey(level, 0.3, at, 2.0);
    EXPECT_EQ(hop.slip_speed_m_s, 0.0) << amplitude;
    EXPECT_NEAR(hop.cycle_speed_m_s, 0.0, 1e-12) << amplitude;
  }
}

TEST(Conveying, AThrowingDeckConveysAndTheStepIsConverged) {
  const auto s = base();
  const std::vector<double> at = {0.2, 0.57};
  const auto path = convey(s, 0.22, at);
  ASSERT_TRUE(std::isfinite(path.arrival_time_s[1]));
  EXPECT_GT(path.flight_fraction, 0.0);  // throw number 1.18 > 1: it leaves the plate every cycle
  // The DEM's base-case bed moves at 0.30 m/s (docs/models.md, "Operating conditions"); the law with
  // bed_friction 0.22 gives 0.40 m/s: within a factor of 1.5 of it (a starting point, not a fit).
  const double v = 0.57 / path.arrival_time_s[1];
  EXPECT_GT(v, 0.2);
  EXPECT_LT(v, 0.45);
  // More amplitude, faster; steeper, faster.
  auto s2 = s;
  s2.amplitude = 2e-3;
  EXPECT_LT(convey(s2, 0.22, at).arrival_time_s[1], path.arrival_time_s[1]);
  auto s3 = s;
  s3.incline_rad = core::units::from_deg(20);
  EXPECT_LT(convey(s3, 0.22, at).arrival_time_s[1], path.arrival_time_s[1]);
}

TEST(ConveyedScreen, AThinBedAttemptsOncePerImpact) {
  const auto s = base();
  const auto f = feed(1e-6);  // a trickle: load far below the crowding load
  const AttemptProbabilities p{std::vector<double>(8, 0.1), std::vector<double>(8, 0.1)};
  BedParameters bed;
  bed.attempts_per_impact = 0.8;
  bed.sliding_attempts = 0;  // landings only
  bed.size_exclusion = 0;    // every size alike
  const auto c = conveyed_bed(s, f, p, bed, 10);
  for (std::size_t b = 1; b < c.travelled.size(); ++b) {
    ASSERT_GT(c.speed_m_s[b], 0);
    EXPECT_LT(c.load_kg_m2[b], 1e-3 * bed.crowding_load);
    // exact but for the crowding factor 1 / (1 + L / L_c) and the coarse factor, both within 1e-3 of 1
    EXPECT_NEAR(c.attempts_per_m[0][b], 0.8 * 20 / c.speed_m_s[b], 2e-3 * 0.8 * 20 / c.speed_m_s[b]) << b;
  }
}

// A plastic point mass on a plate vibrating normal to itself (z_p = A sin(w t), Gamma = A w^2 / g normal to
// the deck) takes off at sin(phi_0) = 1 / Gamma and lands at the first phi_1 > phi_0 where its parabola
// meets the plate: Gamma (sin phi_1 - sin phi_0) = Gamma cos(phi_0) (phi_1 - phi_0) - (phi_1 - phi_0)^2 / 2
// (phases in radians, lengths in g / w^2). Its flight fraction is (phi_1 - phi_0) / 2 pi while that is
// below 1 (Gamma < sqrt(1 + pi^2) = 3.30); it lands once a cycle until the period doubles (Gamma near 4.6)
// and never leaves the plate below Gamma = 1.
TEST(Conveying, FlightAndImpactsOfAPlasticMassAreTheClosedForm) {
  auto s = base();
  const std::vector<double> at = {0.57};
  auto with_throw = [&](double gamma) {
    const double w = 2 * std::numbers::pi * s.frequency_hz;
    s.amplitude = gamma * 9.81 * std::cos(s.incline_rad) / (w * w * std::sin(s.vibration_angle_rad));
    return convey(s, 0.22, at);
  };
  auto flight_fraction = [](double gamma) {
    const double phi0 = std::asin(1 / gamma);
    auto gap = [&](double phi) {  // the mass's height above the plate, g / w^2
      const double x = phi - phi0;
      return gamma * std::cos(phi0) * x - 0.5 * x * x - gamma * (std::sin(phi) - std::sin(phi0));
    };
    double lo = phi0 + 1e-3, hi = phi0 + 2 * std::numbers::pi;  // gap > 0 at lo, < 0 at hi for gamma < 3.3
    for (int k = 0; k < 100; ++k) (gap(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
    return (lo - phi0) / (2 * std::numbers::pi);
  };
  // The closing speed at the landing phase phi_1 = phi_0 + 2 pi x flight: the plate's normal speed
  // Gamma cos(phi_1) less the mass's, Gamma cos(phi_0) - (phi_1 - phi_0), in units of g cos(alpha) / w.
  auto closing_speed = [&](double gamma) {
    const double phi0 = std::asin(1 / gamma), x = 2 * std::numbers::pi * flight_fraction(gamma);
    const double w = 2 * std::numbers::pi * s.frequency_hz;
    return (gamma * std::cos(phi0 + x) - gamma * std::cos(phi0) + x) * 9.81 * std::cos(s.incline_rad) / w;
  };
  const auto still = with_throw(0.8);
  EXPECT_EQ(still.impacts_per_s, 0.0);
  EXPECT_EQ(still.flight_fraction, 0.0);
  for (double gamma : {1.18, 1.5, 2.0, 2.5, 3.0}) {
    const auto path = with_throw(gamma);
    EXPECT_DOUBLE_EQ(path.impacts_per_s, 20.0) << gamma;
    // Within three steps of 1/128 of a cycle: the landing falls within a step, the take-off within two
    // (it grazes: the mass leaves the plate at zero relative speed and acceleration, so the stepped mass
    // separates late; 2.6 steps late at 1.18, under 2 from 1.5 up).
    EXPECT_NEAR(path.flight_fraction, flight_fraction(gamma), 3.0 / 128) << gamma;
    // The same three steps of phase, at the largest relative acceleration the two can have, (Gamma + 1)
    // g cos(alpha), bound the closing speed's error.
    const double w = 2 * std::numbers::pi * s.frequency_hz;
    const double step_speed = (gamma + 1) * 9.81 * std::cos(s.incline_rad) / w * 2 * std::numbers::pi / 128;
    EXPECT_NEAR(path.impact_speed_m_s, closing_speed(gamma), 3 * step_speed) << gamma;
    EXPECT_GT(path.impact_speed_m_s, 0.0) << gamma;
  }
  EXPECT_EQ(still.impact_speed_m_s, 0.0);
  EXPECT_DOUBLE_EQ(with_throw(4.0).impacts_per_s, 20.0);  // flights a cycle long, once a cycle
  EXPECT_NEAR(with_throw(4.0).flight_fraction, 1.0, 3.0 / 128);
  EXPECT_LT(with_throw(5.0).impacts_per_s, 20.0);  // period doubled: fewer landings than cycles
}

TEST(ConveyedScreen, ADeckThatNeverThrowsAttemptsPerHoleCrossed) {
  auto s = base();
  s.amplitude = 0.6e-3;  // throw number 0.71: the bed slides with the plate, never thrown
  s.incline_rad = core::units::from_deg(20);
  ASSERT_LT(normal_throw_number(s), 1.0);
  const AttemptProbabilities p{std::vector<double>(8, 0.1), std::vector<double>(8, 0.1)};
  BedParameters bed;
  bed.friction = 0.2;
  bed.sliding_attempts = 0.7;
  bed.size_exclusion = 0;
  const auto c = conveyed_bed(s, feed(1e-6), p, bed, 10);
  for (std::size_t b = 1; b < c.travelled.size(); ++b)
    // tan(20 deg) = 0.36 > 0.2: the mass slides down without ever sticking, so it slips one metre per
    // metre; exact but for the crowding and coarse factors, within 1e-3 of 1 in a trickle
    EXPECT_NEAR(c.attempts_per_m[0][b], 0.7 / s.pitch_y(), 2e-3 * 0.7 / s.pitch_y()) << b;
  // With g_0 > 0 the coarse attempt less than the fines even in a trickle, by exp(-g_0 (d/d_mean - 1)).
  bed.size_exclusion = 0.5;
  const auto sized = conveyed_bed(s, feed(1e-6), p, bed, 10);
  const double d_mean = 0.125 * (1.0 + 1.5 + 2.0 + 2.5 + 3.0 + 3.25 + 4.0 + 5.0);  // mm, at the feed end
  EXPECT_NEAR(sized.attempts_per_m[7][0] / sized.attempts_per_m[0][0], std::exp(-0.5 * (5.0 - 1.0) / d_mean),
              1e-3);
  // The DEM's p per attempt of such a deck is the sliding one; of a thrown deck it lies between the two.
  EXPECT_DOUBLE_EQ(mean_attempt_probability(s, bed, deck_path(s, bed), 0.3, 0.1), 0.1);
  const double mixed = mean_attempt_probability(base(), bed, deck_path(base(), bed), 0.3, 0.1);
  EXPECT_GT(mixed, 0.1);
  EXPECT_LT(mixed, 0.3);
}

TEST(ConveyedScreen, ALandingSeesTheSlotsOrientationAsLongAsItsBedIsOnThePlate) {
  // The shape law's orientation term r^-s on a landing is weighted by the bed's time on the plate, 1 - phi:
  // OA f^(k r^-(s (1 - phi))), the full law for a bed that never leaves the plate, the isotropic OA f^k for
  // one always in flight.
  auto slot = base();
  slot.aperture_y = 7e-3;  // 3.5 x 7 mm, along the flow: r = 2
  const std::vector<double> law = {1.2, 0.8};
  const double d = 3e-3, f = (1 - d / slot.aperture_x) * (1 - d / slot.aperture_y);
  EXPECT_NEAR(ShapeProbability::oriented_probability(slot, d, law, 0.0), slot.open_area() * std::pow(f, 1.2),
              1e-15);
  EXPECT_DOUBLE_EQ(ShapeProbability::oriented_probability(slot, d, law, 1.0),
                   ShapeProbability::probability(slot, d, law));
  using Model = ConveyedScreen<ShapeProbability>;
  std::vector<double> params = law;
  const auto bed = default_values(bed_parameters());
  params.insert(params.end(), bed.begin(), bed.end());
  const core::Feed fd = feed(0.1);
  for (double amplitude : {0.6e-3, 1e-3, 3e-3}) {  // throw numbers 0.71 (never thrown), 1.18, 3.5
    slot.amplitude = amplitude;
    const auto path = convey(slot, effective_friction(slot, Model::bed(params)), std::vector<double>{0.5});
    const auto p = Model::probabilities(slot, fd, params, path);
    const auto seen = landing_view(slot, Model::bed(params));
    const double fs = (1 - d / seen.aperture_x) * (1 - d / seen.aperture_y);
    const double expected =
        seen.open_area() *
        std::pow(fs, 1.2 * std::pow(seen.shape_ratio(), -0.8 * (1 - path.flight_fraction)));
    EXPECT_NEAR(p.landing[4], expected, 1e-12) << amplitude;  // class 4: 3 mm
  }
}

TEST(ConveyedScreen, FrailtyMixesTheSurvivalOverParticlesAndLowersTheMeasuredP) {
  // In a trickle with every size alike the hazard per metre does not depend on what has passed, so the
  // cumulative hazard H at the deck's end is -ln(S) of the homogeneous march, and a gamma frailty of
  // variance c leaves (1 + c H)^(-1/c) of the class. A DEM run's p per attempt (passes over attempts) is
  // then p (1 - S_c) / (integral of S_c over H) = p (1 - S_c) (c - 1) / ((1 + c H)^(1 - 1/c) - 1), below p.
  const auto s = base();
  const core::Feed trickle = feed(1e-9);
  const AttemptProbabilities p{std::vector<double>(8, 0.05), std::vector<double>(8, 0.05)};
  BedParameters bed;
  bed.size_exclusion = 0;
  bed.coarse_exclusion = 0;
  bed.sliding_attempts = 0;  // landings only: the landings' p is the class's
  const auto plain = conveyed_bed(s, trickle, p, bed, 10);
  bed.frailty = 0.6;
  const auto mixed = conveyed_bed(s, trickle, p, bed, 10);
  const std::size_t nb = plain.travelled.size();
  const double h = -std::log(plain.cumulative[nb - 1] > 0 ? 1.0 - plain.cumulative[nb - 1] : 1.0);
  ASSERT_GT(h, 0.5);  // enough passes for the frailty to matter
  const double c = bed.frailty, s_c = std::pow(1.0 + c * h, -1.0 / c);
  EXPECT_NEAR(1.0 - mixed.cumulative[nb - 1], s_c, 1e-9);
  EXPECT_NEAR(plain.mean_p_landing[0], 0.05, 1e-12);
  const double ratio = (1.0 - s_c) * (c - 1.0) / (std::pow(1.0 + c * h, 1.0 - 1.0 / c) - 1.0);
  // The march's midpoint sums against the closed form: within 1e-3 (4 sub-steps a segment).
  EXPECT_NEAR(mixed.mean_p_landing[0], 0.05 * ratio, 1e-3 * 0.05 * ratio);
  EXPECT_LT(ratio, 0.9);
}

TEST(ConveyedScreen, ALoadedBedPressesItsNearMeshThrough) {
  // Under a load L the law's exponent is k e^(-L / L_p): the p of every class at a load is the law's with
  // that exponent, and a loaded bed's measured p of a near-mesh class rises with the pressing.
  using Model = ConveyedScreen<ShapeProbability>;
  const auto m = find_model("shape-conveyed");
  auto params = default_values(m.parameters);
  params[m.parameter_index("pressing_load", "test")] = 4.0;
  const auto s = base();
  const auto path = deck_path(s, Model::bed(params));
  AttemptProbabilities loaded;
  Model::fill_probabilities(s, feed(0.3), params, path, 2.0, loaded);
  auto pressed = params;
  pressed[0] *= std::exp(-0.5);
  const auto thin = Model::probabilities(s, feed(0.3), pressed, path);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(loaded.landing[i], thin.landing[i]) << i;
    EXPECT_DOUBLE_EQ(loaded.sliding[i], thin.sliding[i]) << i;
  }
  EXPECT_NEAR(pressing_factor(2.0, Model::bed(params)), std::exp(-0.5), 1e-15);
  const auto free = m.attempt_kinds(s, feed(0.3), default_values(m.parameters), 10);
  const auto kinds = m.attempt_kinds(s, feed(0.3), params, 10);
  EXPECT_GT(kinds.p_landing[5], free.p_landing[5]);  // 3.25 mm on 3.5 mm
}

TEST(ConveyedScreen, AHardLandingPassesLessPerAttempt) {
  // The impact factor (u / 0.3 m/s)^-e on a landing's p, u the law's closing speed at landing.
  auto s = base();
  BedParameters bed;
  bed.impact_exponent = 0.4;
  const auto soft = deck_path(s, bed);
  s.amplitude = 2.5e-3;  // throw number 2.9: a longer flight, a harder landing
  const auto hard = deck_path(s, bed);
  ASSERT_GT(hard.impact_speed_m_s, soft.impact_speed_m_s);
  EXPECT_NEAR(impact_factor(soft, bed), std::pow(soft.impact_speed_m_s / 0.3, -0.4), 1e-12);
  EXPECT_GT(impact_factor(soft, bed), impact_factor(hard, bed));
  bed.impact_exponent = 0;
  EXPECT_EQ(impact_factor(hard, bed), 1.0);
  s.amplitude = 0.6e-3;  // never thrown: no landing to weight
  bed.impact_exponent = 0.4;
  EXPECT_EQ(impact_factor(deck_path(s, bed), bed), 1.0);
}

TEST(ConveyedScreen, PassingRespondsToHowTheScreenIsRun) {
  const auto m = find_model("shape-conveyed");
  auto params = default_values(m.parameters);
  auto passing = [&](const core::ScreenDesign& s, double rate) {
    const auto r = m.predict(s, feed(rate), params, 10);
    return r.classes[5].fraction_passing;  // 3.25 mm on 3.5 mm: near-mesh
  };
  const auto s = base();
  const double p0 = passing(s, 0.15);
  EXPECT_GT(p0, 0.0);
  EXPECT_LT(p0, 1.0);
  EXPECT_LT(passing(s, 0.45), p0) << "three times the feed: a deeper bed passes less of the near-mesh";
  // In a thin bed (a trickle, no crowding) a steeper deck conveys faster: fewer attempts per metre. (In a
  // loaded bed the thinner bed of the faster deck works the other way; the DEM says which wins.)
  auto steep = s;
  steep.incline_rad = core::units::from_deg(25);
  EXPECT_LT(passing(steep, 1e-5), passing(s, 1e-5));
  auto r = m.predict(s, feed(0.15), params, 10);
  for (const auto& c : r.classes)
    for (std::size_t k = 1; k < c.along_deck_fraction.size(); ++k) EXPECT_GE(c.along_deck_fraction[k], 0.0);
}

}  // namespace
