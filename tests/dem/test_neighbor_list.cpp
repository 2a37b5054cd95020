// The Verlet list against brute force: every pair closer than R_i + R_j + skin (minimum image in the
// periodic directions) appears exactly once, in the row of its larger sphere (of equal ones, the larger
// id), and no other pair does; and the list is the same whatever number of threads builds it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "sift/dem/neighbor_list.hpp"

namespace {

using namespace sift::dem;

// Radii uniform in [0.5, 2.5] mm, or (classes > 0) drawn from that many equal-radius classes between
// r_min and r_max, so that equal radii (the tie rule) and radius ratios far from 1 both occur.
Particles random_spheres(int n, const Periodicity& box, double height, int classes = 0, double r_min = 0.5e-3,
                         double r_max = 2.5e-3) {
  Particles p;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const double f = classes > 0 ? std::floor(u(rng) * classes) / std::max(1, classes - 1) : u(rng);
    p.add({{u(rng) * box.x, u(rng) * box.y, u(rng) * height},
           {},
           {},
           r_min + f * (r_max - r_min),
           2500,
           static_cast<std::uint64_t>(k),
           0});
  }
  return p;
}

bool listed_under(const Particles& p, std::uint32_t a, std::uint32_t b) {
  return p.radius[a] > p.radius[b] || (p.radius[a] == p.radius[b] && p.id[a] > p.id[b]);
}

// The listed pairs as (row, other), checking each is in the row the rule gives and listed once.
std::set<std::pair<std::uint32_t, std::uint32_t>> pairs_of(const NeighborList& l, const Particles& p) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> s;
  const auto off = l.offsets();
  const auto nbr = l.neighbors();
  for (std::size_t i = 0; i + 1 < off.size(); ++i)
    for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
      EXPECT_TRUE(listed_under(p, static_cast<std::uint32_t>(i), nbr[k])) << i << " " << nbr[k];
      EXPECT_TRUE(s.insert({static_cast<std::uint32_t>(i), nbr[k]}).second) << "pair listed twice";
      EXPECT_EQ(l.owners()[k], i);
      if (k > off[i]) {
        EXPECT_LT(nbr[k - 1], nbr[k]) << "row not ascending";
      }
    }
  return s;
}

// Sorts p by cell, as the engine keeps it, and checks the list built from it against brute force, and
// the same list for 2 and 3 threads.
void check_against_brute_force(Particles p, const Periodicity& box, double skin, std::size_t min_pairs) {
  NeighborList l;
  std::vector<std::uint32_t> order;
  const std::vector<std::uint8_t> none(p.size(), 0);
  l.spatial_order(p, none, box, skin, order);
  p.permute(order);
  std::set<std::pair<std::uint32_t, std::uint32_t>> brute;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (norm2(box.wrap(p.x[i] - p.x[j])) < cut * cut)
        brute.insert(listed_under(p, i, j) ? std::pair{i, j} : std::pair{j, i});
    }
  ASSERT_GT(brute.size(), min_pairs);  // a dense enough gas for the test to mean something
  l.build(p, box, skin, 1);
  EXPECT_EQ(pairs_of(l, p), brute);
  const std::vector<std::uint32_t> offsets(l.offsets().begin(), l.offsets().end());
  const std::vector<std::uint32_t> neighbors(l.neighbors().begin(), l.neighbors().end());
  for (int threads : {2, 3}) {
    l.build(p, box, skin, threads);
    EXPECT_TRUE(std::equal(offsets.begin(), offsets.end(), l.offsets().begin(), l.offsets().end()));
    EXPECT_TRUE(std::equal(neighbors.begin(), neighbors.end(), l.neighbors().begin(), l.neighbors().end()));
  }
}

TEST(NeighborList, HoldsExactlyThePairsWithinTheSkinForAnyThreadCount) {
  const Periodicity box{0.03, 0.05};
  check_against_brute_force(random_spheres(1500, box, 0.02), box, 0.7e-3, 1000);
}

// A bed of 0.5 mm and 2.5-5 mm spheres, as the screen's feed has: cells are sized for the smallest pair
// and the large spheres search many of them, so pairs of every size ratio must still be found once.
TEST(NeighborList, FindsThePairsOfAStronglyPolydisperseBed) {
  const Periodicity box{0.03, 0.0};
  check_against_brute_force(random_spheres(2000, box, 0.03, 6, 0.25e-3, 2.5e-3), box, 0.5e-3, 1000);
}

// An open X (the runs of candidates along X clipped at the grid's ends rather than wrapped round it).
TEST(NeighborList, FindsThePairsAlongAnOpenX) {
  const Periodicity spread{0.03, 0.04}, open_x{0.0, 0.04};
  check_against_brute_force(random_spheres(1500, spread, 0.02, 5, 0.3e-3, 2.5e-3), open_x, 0.5e-3, 800);
}

// A periodic axis only a few cells long for the largest sphere's reach: every cell is searched once, at
// its nearest image.
TEST(NeighborList, SearchesAShortPeriodicAxisOnce) {
  const Periodicity box{0.012, 0.04};
  check_against_brute_force(random_spheres(800, box, 0.02, 4, 0.3e-3, 2.5e-3), box, 0.5e-3, 300);
}

}  // namespace
