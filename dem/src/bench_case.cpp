#include "sift/dem/bench_case.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>

#include "sift/core/random.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/engine.hpp"
#include "sift/dem/impact.hpp"
#include "sift/dem/slab_decomposition.hpp"
#include "sift/dem/state_io.hpp"

namespace sift::dem {

BenchResult run_bench(const BenchOptions& o, bool progress) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  core::Material m;
  m.density_kg_m3 = 2500;
  m.young_pa = 1e7;
  m.poisson = 0.29;
  m.surface = {0.3, 0.002, 0.0};
  // gamma_n for restitution 0.5 of a mid-size sphere at a typical bed impact speed (0.5 m/s); the
  // restitution of eq. 3 varies only weakly (as v^{1/5}) with speed.
  ImpactSetup imp;
  imp.material = m;
  imp.diameter = 3e-3;
  imp.speed = 0.5;
  m.surface.damping_s = damping_for_restitution(imp, 0.5);

  const double a = 0.065 / 12.0;  // lattice spacing > largest diameter
  const int nx = 12, nz = 15;
  const std::int64_t per_layer_row = std::int64_t{nx} * nz;
  const int ny = static_cast<int>((o.particles + per_layer_row - 1) / per_layer_row);
  EngineConfig cfg;
  cfg.pair_law = ContactLaw::between(m, m.surface);
  cfg.deck_law = cfg.pair_law;
  cfg.gravity = {0, 0, -core::units::kGravity};
  cfg.time_step = o.settle_step;
  cfg.skin = 1e-3;
  cfg.box = {nx * a, ny * a};
  cfg.threads = o.threads;
  cfg.team_threads = o.threads;  // a figure of that many threads, not of the pacer's choice
  Deck deck = FlatDeck{};
  if (o.apertures) {
    core::ScreenDesign d;
    // Holes smaller than the smallest sphere, so that the bed stays and every floor contact is resolved
    // against the hole lattice (faces, rim edges, corners): pitch 2.5 mm = 65 mm / 26 across, and along
    // Y the pitch nearest 2.5 mm that tiles the periodic length, so the lattice is seamless across it.
    d.aperture_x = d.aperture_y = 1.4e-3;
    d.bar_x = 1.1e-3;
    d.bar_y = cfg.box.y / std::round(cfg.box.y / 2.5e-3) - d.aperture_y;
    d.width = cfg.box.x;
    d.thickness = 1e-3;
    // The plate's ends must be out of reach of the periodic bed: it sits far inside a very long plate.
    d.length = 1e9;
    cfg.deck_origin = {0.0, -1000.0 * d.pitch_y(), 0.0};
    deck = PerforatedDeck(d);
  }
  Engine e(cfg, deck);
  static constexpr double kDiameters[6] = {1.5e-3, 2.0e-3, 2.5e-3, 3.0e-3, 4.0e-3, 5.0e-3};
  std::mt19937_64 rng(1234);
  // Uniform in [-0.2, 0.2) mm from core/random.hpp: the same bed on every standard library (a
  // std::uniform_real_distribution is drawn each library's own way).
  auto jitter = [](std::mt19937_64& g) { return -2e-4 + 4e-4 * core::uniform01(g); };
  std::int64_t id = 0;
  for (int k = 0; k < nz && id < o.particles; ++k)
    for (int j = 0; j < ny && id < o.particles; ++j)
      for (int i = 0; i < nx && id < o.particles; ++i, ++id) {
        const int cls = static_cast<int>(id % 6);  // equal numbers per class
        const Vec3 x{(i + 0.5) * a + jitter(rng), (j + 0.5) * a + jitter(rng), (k + 1.5) * a + jitter(rng)};
        e.add({x,
               {0, 0, -0.5},
               {},
               0.5 * kDiameters[cls],
               m.density_kg_m3,
               static_cast<std::uint64_t>(id),
               cls});
      }
  auto run_for = [&](double seconds, const char* phase) {
    const auto n = static_cast<std::int64_t>(std::llround(seconds / e.config().time_step));
    for (std::int64_t s = 0; s < n; ++s) {
      e.step();
      if (progress && s % 10000 == 0)
        std::fprintf(stderr, "\rbench: %s %.3f s  ", phase, static_cast<double>(s) * e.config().time_step);
    }
  };
  // The settled, warmed bed depends only on these: a stored one is reused when they match.
  const std::string key = "sift-bench-v3 " + std::to_string(o.particles) + " " + std::to_string(o.apertures) +
                          " " + std::to_string(o.settle_time) + " " + std::to_string(o.warm_time) + " " +
                          std::to_string(o.settle_step);
  bool loaded = false;
  if (!o.state_file.empty()) {
    std::ifstream in(o.state_file, std::ios::binary);
    if (in) {
      std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      StateReader r(std::as_bytes(std::span<const char>(raw)));
      if (r.get_string() == key) {
        e.load(r);
        loaded = true;
      }
    }
  }
  if (!loaded) {
    run_for(o.settle_time, "settle");
    e.set_gravity({0, core::units::kGravity * std::sin(core::units::from_deg(15.0)),
                   -core::units::kGravity * std::cos(core::units::from_deg(15.0))});
    e.set_clock(0.0, e.step_count());
    e.set_motion({1e-3, 20.0, core::units::from_deg(90.0)});
    run_for(o.warm_time, "warm-up");
    if (!o.state_file.empty()) {
      StateWriter w;
      w.put_string(key);
      e.save(w);
      std::ofstream out(o.state_file, std::ios::binary);
      out.write(reinterpret_cast<const char*>(w.bytes().data()),
                static_cast<std::streamsize>(w.bytes().size()));
    }
  }
  std::unique_ptr<SlabDecomposition> slabs;
  Transport* net = o.transport && o.transport->size() > 1 ? o.transport : nullptr;
  if (net) {
    std::vector<double> bounds;
    for (int k = 0; k <= net->size(); ++k) bounds.push_back(cfg.box.y * k / net->size());
    slabs = std::make_unique<SlabDecomposition>(*net, bounds, cfg.box.y);
    for (std::size_t i = 0; i < e.owned_count(); ++i)
      if (slabs->owner_of(e.particles().x[i].y) != net->rank()) e.remove(i);
    e.set_decomposition(slabs.get());
  }
  e.set_time_step(o.time_step);
  e.set_prune_interval(o.prune_interval);
  e.run(static_cast<std::int64_t>(o.untimed_steps));
  const auto t1 = clock::now();

  auto total = [&](std::int64_t v) { return net ? net->sum(v) : v; };
  BenchResult r;
  r.particles = total(static_cast<std::int64_t>(e.live_count()));
  r.contacts_per_particle_min = 1e300;
  const std::size_t builds0 = e.neighbor_builds();
  const std::int64_t prunings0 = e.prunings();
  double contact_sum = 0;
  std::int64_t samples = 0;
  const auto t_start = clock::now();
  for (std::int64_t s = 0; s < o.steps; ++s) {
    e.step();
    if (s % 100 == 0) {
      const auto c = e.counts();
      // Pairs across an edge are counted by both parts.
      const double cpp = static_cast<double>(total(2 * c.pair_contacts + c.deck_contacts)) /
                         static_cast<double>(r.particles);
      contact_sum += cpp;
      ++samples;
      r.contacts_per_particle_min = std::min(r.contacts_per_particle_min, cpp);
      r.contacts_per_particle_max = std::max(r.contacts_per_particle_max, cpp);
    }
  }
  const auto t_end = clock::now();
  if (progress) std::fprintf(stderr, "\r%60s\r", "");
  r.wall_time_s = std::chrono::duration<double>(t_end - t_start).count();
  if (net) {
    const double mine = r.wall_time_s;
    r.wall_time_s = net->max(mine);  // the run takes as long as its slowest part
    r.parts = net->size();
    r.ghosts_per_particle = static_cast<double>(net->sum(static_cast<std::int64_t>(slabs->ghosts()))) /
                            static_cast<double>(r.particles);
    r.refresh_bytes_per_step =
        static_cast<double>(net->sum(static_cast<std::int64_t>(slabs->refresh_bytes()))) / net->size();
  }
  r.setup_time_s = std::chrono::duration<double>(t1 - t0).count();
  r.steps = o.steps;
  r.threads = e.config().threads;
  r.time_step_s = o.time_step;
  r.damping_s = m.surface.damping_s;
  r.particle_steps_per_s = static_cast<double>(r.particles) * static_cast<double>(o.steps) / r.wall_time_s;
  r.contacts_per_particle = samples ? contact_sum / samples : 0;
  r.neighbor_builds = static_cast<std::int64_t>(e.neighbor_builds() - builds0);
  r.prunings = e.prunings() - prunings0;
  r.engine_memory_bytes = static_cast<std::size_t>(total(static_cast<std::int64_t>(e.memory_bytes())));
  r.neighbors_per_particle = static_cast<double>(total(static_cast<std::int64_t>(e.neighbor_pairs()))) /
                             static_cast<double>(r.particles);
  return r;
}

}  // namespace sift::dem
