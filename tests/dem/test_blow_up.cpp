// Blow-ups are caught (docs/physics.md, "Blow-ups"): an impact the time step cannot resolve, or a
// non-finite state, stops the engine with BlowUp naming the spheres, the time and the overlap; a
// resolved impact of the same spheres does not.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sift/core/contact_time.hpp"
#include "sift/dem/blow_up.hpp"
#include "sift/dem/engine.hpp"

namespace {

using namespace sift::dem;
using sift::core::Material;

constexpr double kRadius = 1e-3;  // m

Material glass_like() {  // the reference cases' soft constants
  Material m;
  m.density_kg_m3 = 2500;
  m.young_pa = 1e7;
  m.poisson = 0.29;
  m.surface = {0.3, 0.002, 5.85e-5};
  return m;
}

// Contact time of two such spheres meeting at `speed` (equal spheres: R_bar = R/2, m* = m/2).
double pair_contact_time(double speed) {
  const Material m = glass_like();
  const double mass = m.sphere_mass(2 * kRadius);
  return sift::core::hertz_contact_time(m.effective_modulus(), 0.5 * kRadius, 0.5 * mass, speed);
}

Engine engine(double dt, Deck deck = NoDeck{}) {
  const Material m = glass_like();
  EngineConfig c;
  c.pair_law = ContactLaw::between(m, m.surface);
  c.deck_law = c.pair_law;
  c.time_step = dt;
  c.skin = 0.5e-3;
  return Engine(c, deck);
}

// Two spheres 0.1 mm apart closing at `speed`.
void add_head_on_pair(Engine& e, double speed) {
  const double rho = glass_like().density_kg_m3;
  e.add({{0, 0, 0}, {0, 0, 0.5 * speed}, {}, kRadius, rho, 7, 0});
  e.add({{0, 0, 2 * kRadius + 1e-4}, {0, 0, -0.5 * speed}, {}, kRadius, rho, 9, 0});
}

TEST(BlowUp, ResolvedImpactRunsThroughAndRebounds) {
  // The control: 1 m/s with a step of a fiftieth of the contact time (the recommended step). The peak
  // overlap is ~7 % of the radius, a quarter of the limit, so the criterion leaves real impacts alone.
  const double speed = 1.0, tc = pair_contact_time(speed);
  Engine e = engine(tc / 50);
  add_head_on_pair(e, speed);
  EXPECT_NO_THROW(e.run(static_cast<std::int64_t>((1e-4 / (0.5 * speed) + 2 * tc) / (tc / 50))));
  EXPECT_LT(e.particles().v[0].z, 0.0);  // sphere 7 bounced back
}

TEST(BlowUp, UnresolvedImpactStopsWithTheSpheresAndTheOverlap) {
  // A step of twice the contact time: in one step the spheres move ~6 peak overlaps into each other.
  const double speed = 1.0, tc = pair_contact_time(speed);
  Engine e = engine(2 * tc);
  add_head_on_pair(e, speed);
  try {
    e.run(100);
    FAIL() << "no blow-up detected";
  } catch (const BlowUp& b) {
    const BlowUpFacts& f = b.facts();
    EXPECT_EQ(f.kind, BlowUpFacts::Kind::kOverlap);
    EXPECT_FALSE(f.with_deck);
    EXPECT_EQ(std::min(f.id_i, f.id_j), 7u);
    EXPECT_EQ(std::max(f.id_i, f.id_j), 9u);
    EXPECT_GT(f.fraction(), kBlowUpOverlapFraction);
    EXPECT_NEAR(f.overlap, f.fraction() * kRadius, 1e-15);
    EXPECT_GT(f.time_s, 0.0);
    const std::string what = b.what();
    EXPECT_NE(what.find("blew up"), std::string::npos) << what;
    EXPECT_NE(what.find("sphere 7"), std::string::npos) << what;
    EXPECT_NE(what.find("% of the smaller radius"), std::string::npos) << what;
  }
}

TEST(BlowUp, DeckImpactNamesTheDeck) {
  const double speed = 5.0;
  Engine e = engine(2 * pair_contact_time(speed), FlatDeck{});
  e.add({{0, 0, kRadius + 1e-5}, {0, 0, -speed}, {}, kRadius, glass_like().density_kg_m3, 3, 0});
  try {
    e.run(100);
    FAIL() << "no blow-up detected";
  } catch (const BlowUp& b) {
    EXPECT_TRUE(b.facts().with_deck);
    EXPECT_EQ(b.facts().id_i, 3u);
    EXPECT_NE(std::string(b.what()).find("the deck"), std::string::npos) << b.what();
  }
}

// A 5 mm sphere landing at 0.9 m/s on a 1 mm sphere that lies on the deck: the fine sphere is squeezed
// between the deck and a body 125 times its mass, about a third of its radius deep with these constants
// (15 % at 0.3 m/s), a resolved impact inside what a case declaring 1 m/s allows. The run of the
// aperture-shape space's 7 x 7 mm design stopped on this at 30.1 % under the old fixed 30 % limit.
double squeeze_a_fine_sphere(Engine& e, double speed) {
  const double rho = glass_like().density_kg_m3, small = 0.5e-3, big = 2.5e-3;
  e.add({{0, 0, small}, {}, {}, small, rho, 1, 0});
  e.add({{0, 0, 2 * small + big + 1e-5}, {0, 0, -speed}, {}, big, rho, 2, 0});
  double deepest = 0;
  for (int k = 0; k < 4000; ++k) {
    e.step();
    const auto& p = e.particles();
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      const double d = std::abs(p.x[1].z - p.x[0].z);
      deepest = std::max(deepest, small + big - d);
    }
  }
  return deepest / small;
}

TEST(BlowUp, AHeavySphereSqueezingAFineOneOnTheDeckIsNoBlowUpWhenDeclared) {
  const double speed = 0.9;
  {
    Engine e = engine(2e-7, FlatDeck{});  // the fixed limit (no declared impact speed) stops it
    EXPECT_THROW(squeeze_a_fine_sphere(e, speed), BlowUp);
  }
  const Material m = glass_like();
  EngineConfig c;
  c.pair_law = ContactLaw::between(m, m.surface);
  c.deck_law = c.pair_law;
  c.time_step = 2e-7;
  c.skin = 0.5e-3;
  c.max_impact_speed = 1.0;
  Engine e(c, FlatDeck{});
  double fraction = 0;
  EXPECT_NO_THROW(fraction = squeeze_a_fine_sphere(e, speed));
  EXPECT_GT(fraction, kBlowUpOverlapFraction);  // deeper than the fixed limit, and resolved
  EXPECT_LT(fraction, kBlowUpOverlapCeiling);
  // The limit it met: 1.5 x the peak of a 1 m/s impact of the 5 mm sphere on the fine one, capped.
  const double limit =
      blow_up_overlap_limit(m.effective_modulus(), 0.5e-3 * 2.5e-3 / 3e-3, m.sphere_mass(5e-3), 1.0, 0.5e-3);
  EXPECT_GT(limit, 0.5 * 0.5e-3);
  EXPECT_LE(limit, kBlowUpOverlapCeiling * 0.5e-3);
  // The same impact at twice the contact time's worth of step is still caught.
  c.time_step = 2e-4;
  Engine coarse(c, FlatDeck{});
  EXPECT_THROW(squeeze_a_fine_sphere(coarse, 3.0), BlowUp);
}

TEST(BlowUp, NonFiniteVelocityStopsBeforeTheNextRebuild) {
  Engine e = engine(1e-6);
  const double rho = glass_like().density_kg_m3;
  e.add({{0, 0, 0}, {}, {}, kRadius, rho, 1, 0});
  e.add({{0.01, 0, 0}, {}, {}, kRadius, rho, 2, 0});
  e.run(10);
  e.mutable_particles().v[1].y = std::numeric_limits<double>::quiet_NaN();
  try {
    e.step();
    FAIL() << "no blow-up detected";
  } catch (const BlowUp& b) {
    EXPECT_EQ(b.facts().kind, BlowUpFacts::Kind::kNonFinite);
    EXPECT_EQ(b.facts().id_i, 2u);
    EXPECT_NE(std::string(b.what()).find("non-finite"), std::string::npos) << b.what();
  }
}

TEST(HertzImpactSpeed, InvertsThePeakOverlap) {
  // Closed-form inverse of xi_max = (5 m* v^2 / 4k)^(2/5): exact up to rounding.
  for (double v : {0.01, 0.5, 3.0, 40.0}) {
    const double xi = sift::core::hertz_peak_overlap(5e6, 4e-4, 2e-6, v);
    EXPECT_NEAR(sift::core::hertz_impact_speed(5e6, 4e-4, 2e-6, xi), v, 1e-12 * v);
  }
}

}  // namespace
