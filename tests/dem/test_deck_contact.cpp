// Engine-level deck geometry (docs/physics.md, "Verification"): spheres settled on a static PerforatedDeck
// through the whole step loop (contact law, histories, integrator), and spheres pushed across rim edges and
// hole corners.
//
// At rest the deck force must balance the weight, and it must be exactly the sum of one Hertz force per
// touching feature, computed here independently from the geometry (distance to the face, rim edge or wall
// plane): a double force where features meet would show up as a second term, or as a rest position whose
// single-feature forces do not balance the weight. The rest tests are frictionless (mu_s = mu_r = 0) so the
// rest position is unique (with friction, tangential springs can lock in any of a continuum of states).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "sift/core/contact_time.hpp"
#include "sift/dem/engine.hpp"

namespace {

using namespace sift::dem;
using sift::core::Material;
using sift::core::ScreenDesign;
using sift::core::Vec3;

constexpr double kG = 9.81;
constexpr double kMm = 1e-3;

Material frictionless(double damping) {
  Material m;
  m.density_kg_m3 = 2500;
  m.young_pa = 1e7;
  m.poisson = 0.29;
  m.surface = {0.0, 0.0, damping};
  return m;
}

ScreenDesign design(double ax, double ay, double thickness) {
  ScreenDesign d;
  d.aperture_x = ax;
  d.aperture_y = ay;
  d.bar_x = d.bar_y = 3.0 * kMm;
  d.width = 10 * d.pitch_x();
  d.length = 0.3;
  d.thickness = thickness;
  return d;
}

/// The contact-resolving step for this sphere size (t_c/50), at a generous impact speed: the closed forms
/// below are single contacts, whose tolerances assume a resolved contact.
double time_step(const Material& m, double diameter) {
  return sift::core::time_step_limits(m, diameter, 0.5).resolved;
}

Engine make_engine(const Material& m, const ScreenDesign& d, double dt, Vec3 gravity) {
  EngineConfig c;
  c.pair_law = ContactLaw::between(m, m.surface);
  c.deck_law = c.pair_law;
  c.gravity = gravity;
  c.time_step = dt;
  c.skin = 0.5 * kMm;
  c.box = {d.width, 0.0};
  return Engine(c, PerforatedDeck(d));
}

/// Elastic Hertz force on a sphere of radius r whose centre c is nearest to the point q of a feature:
/// (2/3) Y~ sqrt(R) xi^{3/2} along (c - q) / |c - q| (R_bar = R for the deck), or zero without overlap.
Vec3 hertz_from_point(const Material& m, const Vec3& c, double r, const Vec3& q) {
  const Vec3 d = c - q;
  const double dist = norm(d);
  const double xi = r - dist;
  if (xi <= 0) return {};
  return (2.0 / 3.0 * m.effective_modulus() * std::sqrt(r) * xi * std::sqrt(xi) / dist) * d;
}

struct Settled {
  Vec3 x;             // centre
  Vec3 deck_force;    // contact load of the last step (the only contacts are with the deck)
  Vec3 speed;         // velocity
  int touches = 0;    // deck features touched
  double weight = 0;  // m |g|
};

Settled settle(Engine& e, const Vec3& start, double r, const Material& m, double time) {
  e.add({start, {}, {}, r, m.density_kg_m3, 0, 0});
  e.run(static_cast<std::int64_t>(time / e.config().time_step));
  const auto& p = e.particles();
  return {p.x[0], p.load[0].force, p.v[0], p.deck_touches[0], p.mass(0) * norm(e.config().gravity)};
}

// Settling tolerance. The rest tests start a few per cent of the static overlap away from equilibrium and
// are damped with gamma_n = 2e-4 s, i.e. a damping ratio of order 0.3-0.5 for the normal mode of these
// soft contacts (period ~1-2 ms); after 60 ms (> 20 damping times) the residual acceleration is below
// 1e-8 g, so 1e-6 of the weight leaves two decades for the slowest (horizontal, rim-seat) mode.
constexpr double kRest = 1e-6;
constexpr double kDamping = 2e-4;
constexpr double kSettleTime = 0.06;

// The force of the engine must be the independent per-feature sum at the rest position to rounding: the
// damping term is gamma_n v_n and v is ~1e-9 of the impact speeds here.
void expect_balanced(const Settled& s, const Vec3& geometric, const Vec3& gravity_dir) {
  EXPECT_LT(norm(s.deck_force + s.weight * gravity_dir), kRest * s.weight)
      << "deck force " << s.deck_force.x << " " << s.deck_force.y << " " << s.deck_force.z;
  EXPECT_LT(norm(geometric + s.weight * gravity_dir), kRest * s.weight)
      << "single-feature sum " << geometric.x << " " << geometric.y << " " << geometric.z;
  EXPECT_LT(norm(s.deck_force - geometric), kRest * s.weight);
}

// A 2 mm sphere on the bar between two holes: one touch (the top face), overlap (m g / K)^{2/3}; it is
// started 5 % off that overlap.
TEST(DeckContact, SphereAtRestOnABarCarriesItsWeightOnce) {
  const Material m = frictionless(kDamping);
  const ScreenDesign d = design(3.5 * kMm, 3.5 * kMm, 1.0 * kMm);
  const double r = 1.0 * kMm;
  Engine e = make_engine(m, d, time_step(m, 2 * r), {0, 0, -kG});
  const auto& deck = std::get<PerforatedDeck>(e.deck());
  const double mass = m.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double k = 2.0 / 3.0 * m.effective_modulus() * std::sqrt(r);
  const double xi = std::pow(mass * kG / k, 2.0 / 3.0);
  // x = 0 is the middle of a bar (holes start at b_x / 2); y the middle of hole row 10.
  const double y = deck.hole_y0(10) + 0.5 * d.aperture_y;
  const Settled s = settle(e, {0.0, y, r - 0.95 * xi}, r, m, kSettleTime);
  EXPECT_EQ(s.touches, 1);
  EXPECT_EQ(deck.hole_at(s.x.x, s.x.y), -1);
  expect_balanced(s, hertz_from_point(m, s.x, r, {s.x.x, s.x.y, 0.0}), {0, 0, -1});
  EXPECT_NEAR(r - s.x.z, xi, 1e-6 * xi);  // one contact: twice the force would sit at 0.63 xi
}

/// Sum of the four rim-edge forces of hole (i, j) on a sphere above the top face, from the geometry alone.
Vec3 four_rims(const Material& m, const PerforatedDeck& deck, int i, int j, const Vec3& c, double r) {
  const double x0 = deck.hole_x0(i), x1 = x0 + deck.aperture_x();
  const double y0 = deck.hole_y0(j), y1 = y0 + deck.aperture_y();
  const double cx = std::clamp(c.x, x0, x1), cy = std::clamp(c.y, y0, y1);
  return hertz_from_point(m, c, r, {x0, cy, 0.0}) + hertz_from_point(m, c, r, {x1, cy, 0.0}) +
         hertz_from_point(m, c, r, {cx, y0, 0.0}) + hertz_from_point(m, c, r, {cx, y1, 0.0});
}

// A 4 mm sphere in a 3.5 mm square hole rests on the four rim edges (the corners are 2.47 mm from the axis:
// out of reach). Started just touching, 0.2 mm off centre in x and y so that the rims must centre it.
TEST(DeckContact, SphereLargerThanTheHoleRestsOnFourRimsWithoutDoubleForces) {
  const Material m = frictionless(kDamping);
  const ScreenDesign d = design(3.5 * kMm, 3.5 * kMm, 1.0 * kMm);
  const double r = 2.0 * kMm;
  Engine e = make_engine(m, d, time_step(m, 2 * r), {0, 0, -kG});
  const auto& deck = std::get<PerforatedDeck>(e.deck());
  const double cx = deck.hole_x0(4) + 1.75 * kMm, cy = deck.hole_y0(12) + 1.75 * kMm;
  const double h0 = std::sqrt(r * r - 1.55 * kMm * 1.55 * kMm);  // touching the nearest rim
  const Settled s = settle(e, {cx - 0.2 * kMm, cy - 0.2 * kMm, h0}, r, m, kSettleTime);
  EXPECT_EQ(s.touches, 4);
  EXPECT_NEAR(s.x.x, cx, 1e-9);
  EXPECT_NEAR(s.x.y, cy, 1e-9);
  expect_balanced(s, four_rims(m, deck, 4, 12, s.x, r), {0, 0, -1});
  // The corner blocks are out of reach: the blend did not act, each rim is a full single touch.
  EXPECT_GT(2 * 1.75 * kMm * 1.75 * kMm + s.x.z * s.x.z, r * r);
  // Closed form of the seat: 4 K xi^{3/2} h / (R - xi) = m g with R - xi = sqrt(a^2/4 + h^2).
  const double dist = std::hypot(1.75 * kMm, s.x.z), xi = r - dist;
  const double k = 2.0 / 3.0 * m.effective_modulus() * std::sqrt(r);
  EXPECT_NEAR(4 * k * xi * std::sqrt(xi) * s.x.z / dist, s.weight, kRest * s.weight);
}

// A 3.4 mm sphere in a 3.0 x 6.0 mm slot (a_x < d < a_y) rests on the two long rim edges, half way along.
TEST(DeckContact, SphereInASlotRestsOnTwoRims) {
  const Material m = frictionless(kDamping);
  const ScreenDesign d = design(3.0 * kMm, 6.0 * kMm, 1.0 * kMm);
  const double r = 1.7 * kMm;
  Engine e = make_engine(m, d, time_step(m, 2 * r), {0, 0, -kG});
  const auto& deck = std::get<PerforatedDeck>(e.deck());
  const double cx = deck.hole_x0(3) + 1.5 * kMm, cy = deck.hole_y0(7) + 3.0 * kMm;
  const double h0 = std::sqrt(r * r - 1.4 * kMm * 1.4 * kMm);  // touching the nearer rim
  const Settled s = settle(e, {cx + 0.1 * kMm, cy, h0}, r, m, kSettleTime);
  EXPECT_EQ(s.touches, 2);
  EXPECT_NEAR(s.x.x, cx, 1e-9);
  expect_balanced(s, four_rims(m, deck, 3, 7, s.x, r), {0, 0, -1});
}

// A 1 mm sphere inside a 5 mm thick plate, pressed into a hole corner by gravity in the deck plane
// (30 deg from -X towards -Y): it rests against the -X and -Y wall faces, 2 touches, each carrying its
// component of the weight, K xi^{3/2} = m g cos(30), m g sin(30). The corner edge is sqrt(2) (R - xi)
// from the centre: out of reach.
TEST(DeckContact, SmallSphereRestsInAHoleCornerOnTwoWalls) {
  const Material m = frictionless(kDamping);
  const ScreenDesign d = design(3.5 * kMm, 3.5 * kMm, 5.0 * kMm);
  const double r = 0.5 * kMm, phi = std::numbers::pi / 6;
  const Vec3 dir{-std::cos(phi), -std::sin(phi), 0.0};
  Engine e = make_engine(m, d, time_step(m, 2 * r), kG * dir);
  const auto& deck = std::get<PerforatedDeck>(e.deck());
  const double x0 = deck.hole_x0(2), y0 = deck.hole_y0(5), z = -2.5 * kMm;
  const Settled s = settle(e, {x0 + r, y0 + r, z}, r, m, kSettleTime);
  EXPECT_EQ(s.touches, 2);
  const Vec3 geometric =
      hertz_from_point(m, s.x, r, {x0, s.x.y, s.x.z}) + hertz_from_point(m, s.x, r, {s.x.x, y0, s.x.z});
  expect_balanced(s, geometric, dir);
  const double k = 2.0 / 3.0 * m.effective_modulus() * std::sqrt(r);
  const double xi_x = std::pow(s.weight * std::cos(phi) / k, 2.0 / 3.0);
  const double xi_y = std::pow(s.weight * std::sin(phi) / k, 2.0 / 3.0);
  EXPECT_NEAR(s.x.x - x0, r - xi_x, 1e-6 * xi_x);
  EXPECT_NEAR(s.x.y - y0, r - xi_y, 1e-6 * xi_y);
  EXPECT_NEAR(s.x.z, z, 1e-12);  // no vertical load: the walls are vertical
}

/// Pushes a sphere of radius r at constant speed along from -> to (kept on the path every step: the
/// position is reset and the engine moves it by one step), undamped and frictionless without gravity, so
/// that the deck force depends on the position alone. Returns the largest |F_k - F_{k-1}| / |x_k - x_{k-1}|
/// over consecutive steps, and checks that the force never exceeds `cap` (the flat plate's at that height).
struct Push {
  double max_slope = 0;
  double first = 0, last = 0, max_force = 0;
};
Push push(const ScreenDesign& d, double r, Vec3 from, Vec3 to, int steps,
          const Material& m = frictionless(0.0)) {
  const double dt = 1e-6;
  Engine e = make_engine(m, d, dt, {0, 0, 0});
  const Vec3 v = (1.0 / (steps * dt)) * (to - from);
  e.add({from, v, {}, r, m.density_kg_m3, 0, 0});
  Push out;
  Vec3 prev_x, prev_f;
  for (int k = 0; k <= steps; ++k) {
    auto& p = e.mutable_particles();
    p.x[0] = from + (static_cast<double>(k) / steps) * (to - from);
    p.v[0] = v;
    p.w[0] = {};
    e.rebuild();
    e.step();
    const Vec3 x = e.particles().x[0], f = e.particles().load[0].force;
    if (k > 0) out.max_slope = std::max(out.max_slope, norm(f - prev_f) / norm(x - prev_x));
    if (k == 0) out.first = norm(f);
    out.last = norm(f);
    out.max_force = std::max(out.max_force, norm(f));
    prev_x = x;
    prev_f = f;
  }
  return out;
}

// Continuity bound. Along the path each touch's overlap is R minus a distance, so it changes by at most
// |dx| per step, and its Hertz force K xi^{3/2} by at most (3/2) K sqrt(xi0) |dx|, xi0 = the face overlap
// (no touch exceeds it). Where walls meet, the corner blend combines at most three such terms (two walls,
// one corner) with weights of at most 1, so the total is (9/2) K sqrt(xi0)-Lipschitz. A jump (a feature
// switching on or off, or counted twice) would be of order K xi0^{3/2} in one step: with |dx| = 1e-8 m
// and xi0 = 1e-6 m the bound is 4.5 % of that.
constexpr int kPushSteps = 40000;

void check_push(const ScreenDesign& d, double r, double xi0, Vec3 from, Vec3 to) {
  const Material m = frictionless(0.0);
  const double k = 2.0 / 3.0 * m.effective_modulus() * std::sqrt(r);
  const double flat = k * xi0 * std::sqrt(xi0);
  const Push p = push(d, r, from, to, kPushSteps);
  EXPECT_NEAR(p.first, flat, 1e-3 * flat);  // starts on the plate ...
  EXPECT_EQ(p.last, 0.0);                   // ... ends clear of every rim: the path crossed the edge
  EXPECT_LE(p.max_force, flat * (1 + 1e-3)) << "never more than the plate without the hole";
  EXPECT_LE(p.max_slope, 4.5 * k * std::sqrt(xi0)) << "force jump between consecutive steps";
}

// Across the -X rim edge of a hole, from the bar into the hole, at a height where the plate overlap is
// 1 um: the edge touch takes over from the face touch at the column boundary and fades out within
// sqrt(2 R xi0) = 45 um.
TEST(DeckContact, PushedAcrossARimEdgeTheForceIsContinuous) {
  const ScreenDesign d = design(3.5 * kMm, 3.5 * kMm, 1.0 * kMm);
  const PerforatedDeck deck(d);
  const double r = 1.0 * kMm, xi0 = 1e-6, z = r - xi0;
  const double x0 = deck.hole_x0(3), y = deck.hole_y0(10) + 1.75 * kMm;
  check_push(d, r, xi0, {x0 - 0.2 * kMm, y, z}, {x0 + 0.2 * kMm, y, z});
}

// Through a hole corner, diagonally and obliquely (the blend weight s_a^2 / (s_a^2 + s_b^2) then varies),
// from the bar crossing into the hole: the two walls share the corner block and must not double it.
TEST(DeckContact, PushedAcrossAHoleCornerTheForceIsContinuousAndNotDoubled) {
  const ScreenDesign d = design(3.5 * kMm, 3.5 * kMm, 1.0 * kMm);
  const PerforatedDeck deck(d);
  const double r = 1.0 * kMm, xi0 = 1e-6, z = r - xi0;
  const double x0 = deck.hole_x0(3), y0 = deck.hole_y0(10);
  check_push(d, r, xi0, {x0 - 0.2 * kMm, y0 - 0.2 * kMm, z}, {x0 + 0.2 * kMm, y0 + 0.2 * kMm, z});
  check_push(d, r, xi0, {x0 - 0.2 * kMm, y0 - 0.06 * kMm, z}, {x0 + 0.2 * kMm, y0 + 0.06 * kMm, z});
}

// With friction the sphere slides at the Coulomb limit, mu_s F_n along the path. Crossing the rim edge
// moves its contact from the top-face feature to the wall feature: the wall contact inherits the face's
// tangential history, so friction carries on instead of dropping to zero for the many steps its spring
// would need to build up again (a drop of ~mu_s = 30 % of the force in one step). Bound: the normal
// force's own continuity bound (above, 4.5 % per 1e-8 m step) plus the friction's share of it and the
// slope of friction build-up at the very start (xi_s grows by 1e-8 m per step towards
// xi_s,max = mu_s 1.2 xi0: about 1.2 % of F per step): 10 % of the plate force per step.
TEST(DeckContact, FrictionCarriesOverARimEdge) {
  const ScreenDesign d = design(3.5 * kMm, 3.5 * kMm, 1.0 * kMm);
  const PerforatedDeck deck(d);
  Material m = frictionless(0.0);
  m.surface.sliding_friction = 0.3;
  const double r = 1.0 * kMm, xi0 = 1e-6, z = r - xi0;
  const double x0 = deck.hole_x0(3), y = deck.hole_y0(10) + 1.75 * kMm;
  const double flat = 2.0 / 3.0 * m.effective_modulus() * std::sqrt(r) * xi0 * std::sqrt(xi0);
  const Push p = push(d, r, {x0 - 0.2 * kMm, y, z}, {x0 + 0.2 * kMm, y, z}, kPushSteps, m);
  const double step = 0.4 * kMm / kPushSteps;
  EXPECT_GT(p.max_force, flat * 1.04);  // friction acts: the total exceeds the normal force alone
  EXPECT_LE(p.max_slope * step, 0.10 * flat) << "force jump between consecutive steps";
}

}  // namespace
