// Cost of one sphere-deck contact query, the per-particle price of deck contact in every DEM step.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "sift/core/screen_design.hpp"
#include "sift/dem/perforated_deck.hpp"

namespace {

using sift::dem::DeckTouch;
using sift::dem::kMaxDeckTouches;
using sift::dem::PerforatedDeck;
using sift::dem::Vec3;

struct Query {
  Vec3 centre;
  double radius;
};

// Spheres of 1-5 mm diameter with their lowest point within about one radius of the plate's faces (the
// particles a DEM step actually queries), on the reference 3.5 mm square-hole deck. Precomputed so the
// loop measures touches() and not the random number generator; 4096 queries fit in L1/L2 and the branch
// pattern over bars and holes is not learnable by the predictor.
std::vector<Query> queries(const PerforatedDeck& deck, bool over_holes_only) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Query> q;
  while (q.size() < 4096) {
    const double r = (0.5 + 2.0 * u(rng)) * 1e-3;
    const Vec3 c{u(rng) * deck.width(), u(rng) * deck.length(),
                 -deck.thickness() - 1.2 * r + u(rng) * (deck.thickness() + 2.4 * r)};
    if (over_holes_only && deck.hole_at(c.x, c.y) < 0) continue;
    q.push_back({c, r});
  }
  return q;
}

void run(benchmark::State& state, bool over_holes_only) {
  const PerforatedDeck deck(sift::core::ScreenDesign{});
  const std::vector<Query> q = queries(deck, over_holes_only);
  DeckTouch out[kMaxDeckTouches];
  std::size_t k = 0;
  for (auto _ : state) {
    const Query& s = q[k++ & 4095];
    benchmark::DoNotOptimize(deck.touches(s.centre, s.radius, out));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_TouchesNearPlate(benchmark::State& state) {
  run(state, false);
}
void BM_TouchesInHoleColumns(benchmark::State& state) {
  run(state, true);
}

}  // namespace

BENCHMARK(BM_TouchesNearPlate);
BENCHMARK(BM_TouchesInHoleColumns);
