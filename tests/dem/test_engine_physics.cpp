// Verification of the engine as a whole against closed forms: motion on inclines with and without slip,
// rolling resistance, energy conservation, lift-off on a vibrating plate, contact history across
// neighbour-list rebuilds, and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "sift/dem/engine.hpp"

namespace {

using namespace sift::dem;
using sift::core::Material;
using sift::core::Vec3;

constexpr double kG = 9.81;

Material material(double mu_s, double mu_r, double damping) {
  Material m;
  m.density_kg_m3 = 2500;
  m.young_pa = 1e7;
  m.poisson = 0.29;
  m.surface = {mu_s, mu_r, damping};
  return m;
}

EngineConfig config(const Material& m, double dt, Vec3 gravity) {
  EngineConfig c;
  c.pair_law = ContactLaw::between(m, m.surface);
  c.deck_law = c.pair_law;
  c.gravity = gravity;
  c.time_step = dt;
  c.skin = 0.5e-3;
  return c;
}

/// Static overlap of a sphere resting on a plane under its weight, from (2/3) Y~ sqrt(R) xi^{3/2} = m g_n.
double rest_overlap(const Material& m, double r, double g_normal) {
  const double mass = m.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return std::pow(mass * g_normal / (2.0 / 3.0 * m.effective_modulus() * std::sqrt(r)), 2.0 / 3.0);
}

Vec3 incline_gravity(double theta) {
  return {0.0, kG * std::sin(theta), -kG * std::cos(theta)};
}

/// A sphere released at rest on a plane inclined by theta (gravity tilted), run for `time`.
Vec3 slide_velocity(double mu_s, double theta, double time) {
  const auto m = material(mu_s, 0.0, 2e-4);
  const double r = 1e-3;
  Engine e(config(m, 2e-6, incline_gravity(theta)), FlatDeck{});
  e.add({{0, 0, r - rest_overlap(m, r, kG * std::cos(theta))}, {}, {}, r, m.density_kg_m3, 0, 0});
  e.run(static_cast<std::int64_t>(time / 2e-6));
  return e.particles().v[0];
}

// Rolling without slip on an incline: a = (5/7) g sin(theta) when mu_s > (2/7) tan(theta). The tangential
// spring adds a tiny elastic lag; 1 % covers it and the start-up of the contact.
TEST(EnginePhysics, RollingDownAnInclineAtFiveSevenths) {
  const double theta = 20.0 * std::numbers::pi / 180.0, t = 0.1;
  const Vec3 v = slide_velocity(0.5, theta, t);
  EXPECT_NEAR(v.y / (5.0 / 7.0 * kG * std::sin(theta) * t), 1.0, 0.01);
}

// Slipping on an incline: with mu_s < (2/7) tan(theta) the sphere slides all the way, the friction force is
// mu_s N and the centre accelerates at g (sin(theta) - mu_s cos(theta)). 1 % as above.
TEST(EnginePhysics, CoulombSlidingOnAnIncline) {
  const double theta = 30.0 * std::numbers::pi / 180.0, mu = 0.1, t = 0.1;
  ASSERT_LT(mu, 2.0 / 7.0 * std::tan(theta));
  const Vec3 v = slide_velocity(mu, theta, t);
  EXPECT_NEAR(v.y / (kG * (std::sin(theta) - mu * std::cos(theta)) * t), 1.0, 0.01);
}

// Rolling resistance: a sphere rolling on a level plane with torque mu_r R N against its spin decelerates
// at (5/7) mu_r g (rolling without slip: m a = F, I a / R = -M - R F) and then stays at rest: the rolling
// torque never reverses the spin.
TEST(EnginePhysics, RollingFrictionStopsARollingSphere) {
  const double mu_r = 0.05, r = 1e-3, v0 = 0.05;
  const auto m = material(0.5, mu_r, 2e-4);
  Engine e(config(m, 2e-6, {0, 0, -kG}), FlatDeck{});
  e.add({{0, 0, r - rest_overlap(m, r, kG)}, {0, v0, 0}, {-v0 / r, 0, 0}, r, m.density_kg_m3, 0, 0});
  const double a = 5.0 / 7.0 * mu_r * kG;
  const double t_half = 0.5 * v0 / a;  // halfway to rest
  e.run(static_cast<std::int64_t>(t_half / 2e-6));
  EXPECT_NEAR(e.particles().v[0].y / (v0 - a * t_half), 1.0, 0.01);
  e.run(static_cast<std::int64_t>(1.5 * t_half / 2e-6));  // well past the stopping time
  EXPECT_LT(std::abs(e.particles().v[0].y), 1e-3 * v0);
  EXPECT_LT(std::abs(e.particles().w[0].x) * r, 1e-3 * v0);
}

// Energy: an undamped, frictionless gas of spheres in a box periodic in X and Y, bouncing on a floor
// under gravity. Velocity Verlet is symplectic for the conservative Hertz force: the energy error stays
// bounded at O((dt/t_c)^2) per collision. With dt = t_c/100 we allow 0.5 % drift over ~300 collisions
// per particle.
TEST(EnginePhysics, EnergyConservedInUndampedFrictionlessGas) {
  const auto m = material(0.0, 0.0, 0.0);
  auto c = config(m, 2e-6, {0, 0, -kG});
  c.box = {0.02, 0.02};
  c.threads = 2;
  Engine e(c, FlatDeck{});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int id = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 8; ++k, ++id) {
        const double r = (id % 2 ? 0.8e-3 : 1.0e-3);
        e.add({{(i + 0.5) * 4e-3, (j + 0.5) * 4e-3, (k + 1) * 4e-3},
               {u(rng), u(rng), u(rng)},
               {},
               r,
               m.density_kg_m3,
               static_cast<std::uint64_t>(id),
               0});
      }
  auto energy = [&] {
    const auto& p = e.particles();
    double en = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double mass = p.mass(i);
      en += 0.5 * mass * norm2(p.v[i]) + 0.5 / p.inv_inertia[i] * norm2(p.w[i]) + mass * kG * p.x[i].z;
      // elastic energy of floor contacts: (2/5) k xi^{5/2}
      const double xi = p.radius[i] - p.x[i].z;
      if (xi > 0) en += 0.4 * (2.0 / 3.0) * m.effective_modulus() * p.sqrt_radius[i] * std::pow(xi, 2.5);
    }
    return en;  // pair elastic energy is left out: it is measured at instants when it is small
  };
  e.run(10);
  const double e0 = energy();
  std::int64_t contacts = 0;
  for (int block = 0; block < 50; ++block) {
    e.run(1000);
    contacts += e.counts().pair_contacts;
  }
  EXPECT_GT(contacts, 0);  // it is a gas, not a set of free flights
  EXPECT_NEAR(energy() / e0, 1.0, 5e-3);
}

// A sphere on a plate vibrating normal to itself loses contact only when the plate's peak downward
// acceleration exceeds g: Gamma = A w^2 / g > 1 (the Hertz contact is stiff: its natural frequency is
// ~kHz, so at 20 Hz it follows quasi-statically).
bool lifts_off(double gamma) {
  const auto m = material(0.3, 0.0, 1e-4);
  const double r = 1e-3, f = 20.0, w = 2 * std::numbers::pi * f;
  Engine e(config(m, 2e-6, {0, 0, -kG}), FlatDeck{});
  e.add({{0, 0, r - rest_overlap(m, r, kG)}, {}, {}, r, m.density_kg_m3, 0, 0});
  e.run(20000);  // settle
  e.set_clock(0.0, e.step_count());
  const double amplitude = gamma * kG / (w * w);
  e.set_motion({amplitude, f, std::numbers::pi / 2});
  // s(t) = A sin(w t) starts at full speed A w: let the sphere start with the plate, not be hit by it.
  e.mutable_particles().v[0].z = amplitude * w;
  bool off = false;
  for (int k = 0; k < 3 * 25000 && !off; ++k) {  // three cycles
    e.step();
    off = e.counts().deck_contacts == 0;
  }
  return off;
}

TEST(EnginePhysics, LiftOffOnlyAboveUnitThrowNumber) {
  EXPECT_FALSE(lifts_off(0.9));
  EXPECT_TRUE(lifts_off(1.1));
}

// A small settled pile under tilted gravity; returns all particle state ordered by id.
std::vector<double> pile_state(int threads, double skin, int steps, int prune_interval = 16, int team = 0) {
  const auto m = material(0.4, 0.01, 1e-4);
  auto c = config(m, 2e-6, incline_gravity(0.2));
  c.box = {0.012, 0.012};
  c.threads = threads;
  c.team_threads = team;
  c.skin = skin;
  c.prune_interval = prune_interval;
  Engine e(c, FlatDeck{});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e-4, 1e-4);
  int id = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 6; ++k, ++id)
        e.add({{(i + 0.5) * 3e-3 + u(rng), (j + 0.5) * 3e-3 + u(rng), (k + 0.6) * 2.6e-3},
               {},
               {},
               (id % 3 ? 1.2e-3 : 1.0e-3),
               m.density_kg_m3,
               static_cast<std::uint64_t>(id),
               0});
  e.run(steps);
  const auto& p = e.particles();
  std::vector<double> s(p.size() * 9);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto k = static_cast<std::size_t>(p.id[i]) * 9;
    const Vec3 q[3] = {p.x[i], p.v[i], p.w[i]};
    for (int a = 0; a < 3; ++a) {
      s[k + 3 * a] = q[a].x;
      s[k + 3 * a + 1] = q[a].y;
      s[k + 3 * a + 2] = q[a].z;
    }
  }
  return s;
}

// Same input, same thread count: bit-identical results, with one thread and with two.
TEST(EnginePhysics, DeterministicForAGivenThreadCount) {
  for (int threads : {1, 2}) {
    const auto a = pile_state(threads, 0.3e-3, 20000), b = pile_state(threads, 0.3e-3, 20000);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << threads;
  }
}

// The OS threads that run the slot ranges (the pacer's team, thread_pacer.hpp) are a performance choice
// only: three ranges run on one, two (one thread takes two of them) or three threads, or on the pacer's
// changing choice, give bit for bit the same state.
TEST(EnginePhysics, TeamOfThreadsChangesNoResult) {
  const auto three = pile_state(3, 0.3e-3, 12000, 16, 3);
  for (int team : {1, 2, 0}) {
    const auto other = pile_state(3, 0.3e-3, 12000, 16, team);
    ASSERT_EQ(three.size(), other.size());
    EXPECT_EQ(std::memcmp(three.data(), other.data(), three.size() * sizeof(double)), 0) << "team " << team;
  }
}

// The pruned pair list is an optimisation only: it leaves out pairs that cannot touch before it is remade,
// and the touching pairs reach the contact kernel in the same order, so the results are bit for bit
// those of testing every Verlet pair every step (prune_interval 0), for a list remade every other step
// or every 16, with one thread and two. The pile falls and settles meanwhile, so spheres move fast
// (prunings often) and slowly (rarely).
TEST(EnginePhysics, PrunedPairListChangesNoResult) {
  for (int threads : {1, 2}) {
    const auto every = pile_state(threads, 0.3e-3, 12000, 0);
    for (int interval : {2, 16}) {
      const auto pruned = pile_state(threads, 0.3e-3, 12000, interval);
      ASSERT_EQ(every.size(), pruned.size());
      EXPECT_EQ(std::memcmp(every.data(), pruned.data(), every.size() * sizeof(double)), 0)
          << threads << " threads, interval " << interval;
    }
  }
}

// Contact history survives rebuilds: a pile rebuilt very often (tiny skin) and one rebuilt rarely (large
// skin) follow the same trajectories (to the rounding differences of another summation order, amplified
// by the chaotic bed over a short run). Losing the tangential history at a rebuild would change the
// friction forces at the first rebuild by up to mu |F_n| and the states by orders of magnitude more.
TEST(EnginePhysics, ContactHistorySurvivesNeighbourRebuilds) {
  const auto often = pile_state(1, 0.01e-3, 4000), rarely = pile_state(1, 2e-3, 4000);
  double worst = 0;
  for (std::size_t k = 0; k < often.size(); k += 9)
    for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(often[k + a] - rarely[k + a]));
  EXPECT_LT(worst, 1e-9);  // metres, after 8 ms
}

}  // namespace
