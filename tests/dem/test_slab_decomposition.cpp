// The slab decomposition (sift/dem/slab_decomposition.hpp, docs/parallel.md) against the undivided engine,
// with the parts run as threads of this process (tests/dem/thread_transport.hpp): every sphere owned by
// exactly one part, momentum conserved (pairs across an edge are computed the same on both parts), the
// same trajectories as one engine, the force of a pair across an edge equal and opposite bit for bit, a
// friction spring kept by a sphere that changes part, checkpoints restored on other layouts, and slabs
// too thin for the halo refused.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <thread>

#include "sift/core/errors.hpp"
#include "sift/dem/engine.hpp"
#include "sift/dem/slab_decomposition.hpp"
#include "sift/dem/state_io.hpp"
#include "thread_transport.hpp"

namespace {

using namespace sift::dem;
using sift::core::Material;

Material material() {
  Material m;
  m.density_kg_m3 = 2500;
  m.young_pa = 1e7;
  m.poisson = 0.29;
  m.surface = {0.3, 0.002, 5e-5};
  return m;
}

EngineConfig config(const Periodicity& box, Vec3 gravity) {
  const Material m = material();
  EngineConfig c;
  c.pair_law = ContactLaw::between(m, m.surface);
  c.deck_law = c.pair_law;
  c.gravity = gravity;
  c.time_step = 1e-6;
  c.skin = 0.5e-3;
  c.box = box;
  return c;
}

struct Final {
  Vec3 x, v, w;
  double mass;
};
using State = std::map<std::uint64_t, Final>;

// Runs `spheres` for `steps` on `parts` parts (1: the plain engine, no decomposition) and returns every
// sphere's final state, checking that each id is owned by exactly one part.
State run(int parts, const std::vector<ParticleInit>& spheres, const EngineConfig& cfg, Deck deck,
          std::int64_t steps) {
  State out;
  if (parts == 1) {
    Engine e(cfg, deck);
    for (const auto& s : spheres) e.add(s);
    e.run(steps);
    const auto& p = e.particles();
    for (std::size_t i = 0; i < e.owned_count(); ++i) out[p.id[i]] = {p.x[i], p.v[i], p.w[i], p.mass(i)};
    return out;
  }
  sift::test::ThreadHub hub(parts);
  std::vector<State> per(parts);
  std::vector<std::string> errors(parts);
  std::vector<std::thread> threads;
  for (int r = 0; r < parts; ++r)
    threads.emplace_back([&, r] {
      try {
        sift::test::ThreadTransport t(hub, r);
        std::vector<double> bounds;
        for (int k = 0; k <= parts; ++k) bounds.push_back(cfg.box.y * k / parts);
        SlabDecomposition d(t, bounds, cfg.box.y);
        Engine e(cfg, deck);
        e.set_decomposition(&d);
        for (const auto& s : spheres)
          if (d.owner_of(s.position.y) == r) e.add(s);
        e.run(steps);
        const auto& p = e.particles();
        for (std::size_t i = 0; i < e.owned_count(); ++i)
          per[r][p.id[i]] = {p.x[i], p.v[i], p.w[i], p.mass(i)};
      } catch (const std::exception& ex) {
        errors[r] = ex.what();
      }
    });
  for (auto& t : threads) t.join();
  for (int r = 0; r < parts; ++r) {
    EXPECT_EQ(errors[r], "") << "part " << r;
    for (const auto& [id, s] : per[r]) EXPECT_TRUE(out.emplace(id, s).second) << "sphere " << id << " twice";
  }
  return out;
}

// A dense periodic gas of 0.9 and 1.1 mm spheres on a lattice of 2.15 mm (neighbours of 1.1 mm overlap by
// up to 0.05 mm), random velocities of +-0.2 m/s and a drift of 0.5 m/s along Y, so that spheres cross the
// slab edges and rebuilds move them between parts while they touch others.
std::vector<ParticleInit> gas(const Periodicity& box) {
  std::vector<ParticleInit> s;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double a = 2.15e-3;
  const int nx = static_cast<int>(box.x / a), ny = static_cast<int>(box.y / a);
  std::uint64_t id = 0;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double r = (i + j + k) % 2 ? 1.1e-3 : 0.9e-3;
        s.push_back({{(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a},
                     {0.2 * u(rng), 0.5 + 0.2 * u(rng), 0.2 * u(rng)},
                     {50 * u(rng), 50 * u(rng), 50 * u(rng)},
                     r,
                     2500,
                     id++,
                     0});
      }
  return s;
}

Vec3 momentum(const State& s) {
  Vec3 p{};
  for (const auto& [id, f] : s) p += f.mass * f.v;
  return p;
}

TEST(SlabDecomposition, OwnsEverySphereOnceAndConservesMomentum) {
  const Periodicity box{5 * 2.15e-3, 30 * 2.15e-3};
  const auto spheres = gas(box);
  State start;
  for (const auto& s : spheres) {
    const double mass = s.density * 4.0 / 3.0 * M_PI * s.radius * s.radius * s.radius;
    start[s.id] = {s.position, s.velocity, s.spin, mass};
  }
  const Vec3 p0 = momentum(start);
  double scale = 0;  // sum of |m v|: the size of the rounding any momentum sum carries
  for (const auto& [id, f] : start) scale += f.mass * norm(f.v);
  for (int parts : {1, 2, 3}) {
    const State end = run(parts, spheres, config(box, {}), NoDeck{}, 2000);
    ASSERT_EQ(end.size(), spheres.size()) << parts << " parts";
    // No external force: momentum changes only by the rounding of the force sums, ~1e-16 of the sum of
    // |m v| per step over 2000 steps. A pair across an edge computed differently on its two parts, or one
    // computed on one part only, would change it by its whole impulse (orders of magnitude more).
    EXPECT_LT(norm(momentum(end) - p0), 1e-12 * scale) << parts << " parts";
  }
}

TEST(SlabDecomposition, FollowsTheUndividedEngine) {
  const Periodicity box{5 * 2.15e-3, 30 * 2.15e-3};
  const auto spheres = gas(box);
  const State one = run(1, spheres, config(box, {}), NoDeck{}, 1000);
  for (int parts : {2, 3}) {
    const State many = run(parts, spheres, config(box, {}), NoDeck{}, 1000);
    ASSERT_EQ(many.size(), one.size());
    double dx = 0, dv = 0;
    for (const auto& [id, f] : one) {
      dx = std::max(dx, norm(box.wrap(many.at(id).x - f.x)));
      dv = std::max(dv, norm(many.at(id).v - f.v));
    }
    // The parts add a sphere's contact forces in another order than one engine does, so the runs differ
    // by rounding, which the dense gas amplifies over 1000 steps (about ten contact times) to far below a
    // nanometre; a missing ghost, pair or history would differ by micrometres (a contact's overlap).
    EXPECT_LT(dx, 1e-9) << parts << " parts";
    EXPECT_LT(dv, 1e-6) << parts << " parts";
  }
}

// Two spheres resting on each other on a frictionless deck, carried along Y across the edge between two
// slabs while the upper one creeps sideways: the friction spring between them (stick, well under Coulomb)
// must survive the move of both to the other part, so the run matches the undivided engine.
TEST(SlabDecomposition, KeepsTheFrictionSpringOfASphereThatChangesPart) {
  const Periodicity box{5 * 2.15e-3, 30 * 2.15e-3};
  EngineConfig cfg = config(box, {0, 0, -9.81});
  cfg.deck_law = ContactLaw::between(material(), {0.0, 0.0, 5e-5});
  const double r = 1e-3, edge = 0.5 * box.y;
  const std::vector<ParticleInit> pair = {
      {{5e-3, edge - 0.6e-3, r - 1e-7}, {0, 0.3, 0}, {}, r, 2500, 0, 0},
      {{5e-3, edge - 0.6e-3, 3 * r - 3e-7}, {0.002, 0.3, 0}, {}, r, 2500, 1, 0},
  };
  const State one = run(1, pair, cfg, FlatDeck{}, 6000);
  const State two = run(2, pair, cfg, FlatDeck{}, 6000);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_GT(one.at(0).x.y, edge + 0.5e-3);  // both crossed the edge
  for (std::uint64_t id : {0u, 1u}) {
    EXPECT_LT(norm(two.at(id).x - one.at(id).x), 1e-12) << id;
    EXPECT_LT(norm(two.at(id).v - one.at(id).v), 1e-10) << id;
  }
  // Without the spring the upper sphere would keep creeping at 2 mm/s; with it, it is pulled back.
  EXPECT_LT(std::abs(one.at(1).v.x - one.at(0).v.x), 0.002);
}

// A pair across the edge is computed on both parts, in the same orientation from the same bits: the force
// each part puts on its own sphere is exactly the opposite of the other's.
TEST(SlabDecomposition, GhostForcesAreEqualAndOppositeBitForBit) {
  const Periodicity box{5 * 2.15e-3, 30 * 2.15e-3};
  const double edge = 0.5 * box.y;
  sift::test::ThreadHub hub(2);
  std::vector<Vec3> force(2), position(2);
  std::vector<std::thread> threads;
  for (int r = 0; r < 2; ++r)
    threads.emplace_back([&, r] {
      sift::test::ThreadTransport t(hub, r);
      SlabDecomposition d(t, {0.0, edge, box.y}, box.y);
      Engine e(config(box, {}), NoDeck{});
      e.set_decomposition(&d);
      // Sliding and spinning past each other, 0.02 mm overlapped, one on each side of the edge.
      if (r == 0)
        e.add({{5e-3, edge - 0.9e-3, 2e-3}, {0.01, 0.05, 0.003}, {30, -20, 10}, 0.9e-3, 2500, 7, 0});
      if (r == 1)
        e.add({{5.2e-3, edge + 1.07e-3, 2.1e-3}, {-0.02, -0.05, 0}, {0, 40, 0}, 1.1e-3, 2500, 3, 0});
      for (int k = 0; k < 20; ++k) e.step();
      ASSERT_EQ(e.owned_count(), 1u);
      force[r] = e.particles().load[0].force;
      position[r] = e.particles().x[0];
    });
  for (auto& t : threads) t.join();
  ASSERT_GT(norm(force[0]), 0.0);  // they do touch
  EXPECT_EQ(force[0].x, -force[1].x);
  EXPECT_EQ(force[0].y, -force[1].y);
  EXPECT_EQ(force[0].z, -force[1].z);
}

// Runs `body` on `parts` parts (threads; 1: the plain engine) and returns every sphere's final state.
template <class Body>
State on_parts(int parts, const EngineConfig& cfg, Body body) {
  State out;
  sift::test::ThreadHub hub(parts);
  std::vector<State> per(parts);
  std::vector<std::thread> threads;
  for (int r = 0; r < parts; ++r)
    threads.emplace_back([&, r] {
      sift::test::ThreadTransport t(hub, r);
      std::vector<double> bounds;
      for (int k = 0; k <= parts; ++k) bounds.push_back(cfg.box.y * k / parts);
      SlabDecomposition d(t, bounds, cfg.box.y);
      Engine e(cfg, NoDeck{});
      if (parts > 1) e.set_decomposition(&d);
      body(e, d, r);
      const auto& p = e.particles();
      for (std::size_t i = 0; i < e.owned_count(); ++i) per[r][p.id[i]] = {p.x[i], p.v[i], p.w[i], p.mass(i)};
    });
  for (auto& t : threads) t.join();
  for (const auto& s : per) out.insert(s.begin(), s.end());
  return out;
}

// A checkpoint written on 2 parts restores on 1, 2 and 3: on 2 the run goes on bit for bit as the
// uninterrupted one, on the others as closely as a run on another layout follows (rounding only).
TEST(SlabDecomposition, CheckpointsRestoreOnAnyLayout) {
  const Periodicity box{5 * 2.15e-3, 30 * 2.15e-3};
  const EngineConfig cfg = config(box, {});
  const auto spheres = gas(box);
  std::vector<std::byte> blob;
  const State straight = on_parts(2, cfg, [&](Engine& e, SlabDecomposition& d, int r) {
    for (const auto& s : spheres)
      if (d.owner_of(s.position.y) == r) e.add(s);
    e.run(500);
    StateWriter w;
    e.save(w);  // collective; the whole bed on part 0
    if (r == 0) blob = w.bytes();
    e.run(500);
  });
  ASSERT_EQ(straight.size(), spheres.size());
  ASSERT_FALSE(blob.empty());
  for (int parts : {1, 2, 3}) {
    const State resumed = on_parts(parts, cfg, [&](Engine& e, SlabDecomposition&, int) {
      StateReader in(blob);
      e.load(in);
      e.run(500);
    });
    ASSERT_EQ(resumed.size(), spheres.size()) << parts << " parts";
    double dx = 0;
    bool same_bits = true;
    for (const auto& [id, f] : straight) {
      const Final& g = resumed.at(id);
      dx = std::max(dx, norm(box.wrap(g.x - f.x)));
      same_bits = same_bits && g.x.x == f.x.x && g.x.y == f.x.y && g.x.z == f.x.z && g.v.x == f.v.x &&
                  g.v.y == f.v.y && g.v.z == f.v.z && g.w.x == f.w.x && g.w.y == f.w.y && g.w.z == f.w.z;
    }
    if (parts == 2) {
      EXPECT_TRUE(same_bits) << "the saving layout must continue bit for bit";
    }
    EXPECT_LT(dx, 1e-9) << parts << " parts";  // as FollowsTheUndividedEngine
  }
}

TEST(SlabDecomposition, RefusesSlabsThinnerThanTwoHalos) {
  const Periodicity box{5 * 2.15e-3, 8e-3};  // two slabs of 4 mm; 2 (2 R_max + skin) = 5.4 mm
  sift::test::ThreadHub hub(2);
  std::vector<std::string> errors(2);
  std::vector<std::thread> threads;
  for (int r = 0; r < 2; ++r)
    threads.emplace_back([&, r] {
      sift::test::ThreadTransport t(hub, r);
      SlabDecomposition d(t, {0.0, 4e-3, 8e-3}, box.y);
      Engine e(config(box, {}), NoDeck{});
      e.set_decomposition(&d);
      e.add({{1e-3, r ? 6e-3 : 2e-3, 1e-3}, {}, {}, 1.1e-3, 2500, static_cast<std::uint64_t>(r), 0});
      try {
        e.step();
      } catch (const sift::core::InputError& ex) {
        errors[r] = ex.what();
      }
    });
  for (auto& t : threads) t.join();
  for (const auto& e : errors) {
    EXPECT_NE(e.find("slab 0 width"), std::string::npos) << e;
    EXPECT_NE(e.find("5.4 mm"), std::string::npos) << e;
  }
}

TEST(SlabDecomposition, RefusesBoundsThatDoNotFitTheParts) {
  sift::test::ThreadHub hub(2);
  sift::test::ThreadTransport t(hub, 0);
  EXPECT_THROW(SlabDecomposition(t, {0.0, 1.0}, 0.0), sift::core::InputError);
  EXPECT_THROW(SlabDecomposition(t, {0.0, 2.0, 1.0}, 0.0), sift::core::InputError);
  EXPECT_THROW(SlabDecomposition(t, {0.0, 0.5, 1.0}, 2.0), sift::core::InputError);
}

}  // namespace
