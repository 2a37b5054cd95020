// The Verlet list against brute force: every pair closer than R_i + R_j + skin (minimum image in the
// periodic directions) appears exactly once, under the smaller slot, and no other pair does; and the list
// is the same whatever number of threads builds it.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>

#include "sift/dem/neighbor_list.hpp"

namespace {

using namespace sift::dem;

Particles random_spheres(int n, const Periodicity& box, double height) {
  Particles p;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < n; ++k)
    p.add({{u(rng) * box.x, u(rng) * box.y, u(rng) * height},
           {},
           {},
           (0.5 + 2.0 * u(rng)) * 1e-3,
           2500,
           static_cast<std::uint64_t>(k),
           0});
  return p;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> pairs_of(const NeighborList& l) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> s;
  const auto off = l.offsets();
  const auto nbr = l.neighbors();
  for (std::size_t i = 0; i + 1 < off.size(); ++i)
    for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
      EXPECT_GT(nbr[k], i);
      EXPECT_TRUE(s.insert({static_cast<std::uint32_t>(i), nbr[k]}).second) << "pair listed twice";
      EXPECT_EQ(l.owners()[k], i);
    }
  return s;
}

TEST(NeighborList, HoldsExactlyThePairsWithinTheSkinForAnyThreadCount) {
  const Periodicity box{0.03, 0.05};
  const double skin = 0.7e-3;
  Particles p = random_spheres(1500, box, 0.02);
  // Sorted by cell, as the engine keeps them.
  NeighborList l;
  std::vector<std::uint32_t> order;
  const std::vector<std::uint8_t> none(p.size(), 0);
  l.spatial_order(p, none, box, skin, order);
  p.permute(order);

  std::set<std::pair<std::uint32_t, std::uint32_t>> brute;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (norm2(box.wrap(p.x[i] - p.x[j])) < cut * cut) brute.insert({i, j});
    }
  ASSERT_GT(brute.size(), 1000u);  // a dense enough gas for the test to mean something

  l.build(p, box, skin, 1);
  const auto one = pairs_of(l);
  EXPECT_EQ(one, brute);
  const std::vector<std::uint32_t> offsets(l.offsets().begin(), l.offsets().end());
  const std::vector<std::uint32_t> neighbors(l.neighbors().begin(), l.neighbors().end());
  for (int threads : {2, 3}) {
    l.build(p, box, skin, threads);
    EXPECT_TRUE(std::equal(offsets.begin(), offsets.end(), l.offsets().begin(), l.offsets().end()));
    EXPECT_TRUE(std::equal(neighbors.begin(), neighbors.end(), l.neighbors().begin(), l.neighbors().end()));
  }
}

}  // namespace
