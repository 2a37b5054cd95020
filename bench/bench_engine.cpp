// Micro-benchmarks of the DEM hot path: the contact kernel alone, a neighbour-list build, and whole steps
// of a small settled bed. The throughput case comparable with the LAMMPS peer is `sift bench`.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "contact_batch.hpp"
#include "sift/dem/contact_law.hpp"
#include "sift/dem/engine.hpp"

namespace {

using namespace sift::dem;

ContactLaw law() {
  sift::core::Material m;
  m.surface = {0.3, 0.002, 5.85e-5};
  return ContactLaw::between(m, m.surface);
}

void BM_ResolveContact(benchmark::State& state) {
  const ContactLaw l = law();
  TangentialHistory h{{1e-6, 0, 0}};
  const Vec3 n{0.0, 0.6, 0.8};
  Vec3 v{0.01, -0.02, -0.1};
  for (auto _ : state) {
    const ContactResult c = resolve_contact(l, h, n, 2e-5, 0.02, v, 1e-6);
    benchmark::DoNotOptimize(c);
    v.x += 1e-9;
  }
}
BENCHMARK(BM_ResolveContact);

// The same kernel over a full batch in SIMD lanes, as the force pass runs it: items are contacts.
void BM_ResolveContactBatch(benchmark::State& state) {
  const ContactLaw l = law();
  ContactBatch b;
  b.size = ContactBatch::kCapacity;
  for (int c = 0; c < b.size; ++c) {
    b.nx[c] = 0.0;
    b.ny[c] = 0.6;
    b.nz[c] = 0.8;
    b.overlap[c] = 2e-5 * (1.0 + 0.01 * c);
    b.sqrt_rbar[c] = 0.02;
    b.vx[c] = 0.01;
    b.vy[c] = -0.02;
    b.vz[c] = -0.1;
    b.set_history(c, {1e-6 * (c % 3), 0, 0});
  }
  for (auto _ : state) {
    b.resolve(l, 1e-6);
    benchmark::DoNotOptimize(b.fx[0]);
    b.vx[0] += 1e-9;
  }
  state.SetItemsProcessed(state.iterations() * b.size);
}
BENCHMARK(BM_ResolveContactBatch);

Engine bed(int n, int threads) {
  EngineConfig c;
  c.pair_law = c.deck_law = law();
  c.gravity = {0, 0, -9.81};
  c.time_step = 2e-6;
  c.skin = 1e-3;
  const double a = 0.065 / 12.0;
  const int rows = (n + 12 * 8 - 1) / (12 * 8);
  c.box = {12 * a, rows * a};
  c.threads = threads;
  Engine e(c, FlatDeck{});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2e-4, 2e-4);
  int id = 0;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < 12 && id < n; ++i, ++id)
        e.add({{(i + 0.5) * a + u(rng), (j + 0.5) * a + u(rng), (k + 0.6) * a},
               {},
               {},
               (1.5e-3 + 0.5e-3 * (id % 6)) * 0.5,
               2500,
               static_cast<std::uint64_t>(id),
               0});
  e.run(20000);  // fall and settle into a bed
  return e;
}

void BM_StepSettledBed(benchmark::State& state) {
  Engine e = bed(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) e.step();
  state.SetItemsProcessed(state.iterations() * state.range(0));  // particle-steps
}
BENCHMARK(BM_StepSettledBed)->Args({2000, 1})->Args({2000, 2})->Unit(benchmark::kMicrosecond);

void BM_NeighborRebuild(benchmark::State& state) {
  Engine e = bed(static_cast<int>(state.range(0)), 1);
  for (auto _ : state) e.rebuild();
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_NeighborRebuild)->Arg(2000)->Unit(benchmark::kMicrosecond);

}  // namespace
