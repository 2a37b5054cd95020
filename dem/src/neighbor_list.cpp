#include "sift/dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sift::dem {

NeighborList::Grid NeighborList::make_grid(const Particles& p, std::span<const std::uint8_t> dead,
                                           const Periodicity& box, double min_cell) const {
  double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!dead.empty() && dead[i]) continue;
    const double c[3] = {p.x[i].x, p.x[i].y, p.x[i].z};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c[d]);
      hi[d] = std::max(hi[d], c[d]);
    }
  }
  Grid g{};
  g.periodic[0] = box.x > 0;
  g.periodic[1] = box.y > 0;
  if (g.periodic[0]) {
    lo[0] = 0;
    hi[0] = box.x;
  }
  if (g.periodic[1]) {
    lo[1] = 0;
    hi[1] = box.y;
  }
  if (lo[0] > hi[0]) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = 0;
      hi[d] = 1e-3;
    }
  }
  // Cells at least min_cell, enlarged when a few stray particles would make the grid much larger than the
  // particle count: at most 16 cells per particle (64 bytes of cell starts; a screen's bed with the empty
  // space above it needs about 9 at 2 R_min + skin, and each halving of the candidates pays for it).
  double cell = min_cell;
  const double limit = 16.0 * static_cast<double>(p.size()) + 64.0;
  for (;;) {
    double total = 1;
    for (int d = 0; d < 3; ++d) {
      const double extent = hi[d] - lo[d];
      const bool per = d < 2 && g.periodic[d];
      int n = per ? std::max(1, static_cast<int>(std::floor(extent / cell)))
                  : std::max(1, static_cast<int>(std::ceil((extent + 1e-12) / cell)));
      g.n[d] = n;
      g.lo[d] = lo[d];
      g.size[d] = per ? extent / n : cell;
      total *= n;
    }
    if (total <= limit) break;
    cell *= 1.5;
  }
  return g;
}

double NeighborList::search_cell_size(const Particles& p, double skin) {
  const std::size_t n = p.size();
  if (n == 0) return skin > 0 ? skin : 1e-3;
  // A sample of the radii (every k-th sphere) stands for the distribution.
  const std::size_t step = std::max<std::size_t>(1, n / 2048);
  std::vector<double> r;
  double volume = 0;
  for (std::size_t i = 0; i < n; i += step) {
    r.push_back(p.radius[i]);
    volume += 4.0 / 3.0 * 3.141592653589793 * p.radius[i] * p.radius[i] * p.radius[i];
  }
  const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
  const double h_min = 2.0 * *lo + skin, h_max = 2.0 * *hi + skin;
  // Spheres per volume in a packed bed (solid fraction 0.6), where the search costs most.
  const double density = 0.6 * static_cast<double>(r.size()) / volume;
  // Cost of a row, in distance tests: a sphere of reach 2 R + skin visits (2 span + 1)^2 lines of cells
  // along X, each one run of candidates (build()); a line costs about as much as 16 candidates (its
  // stencil test, the square root of its reach, its bounds and their cache misses), and each of its
  // 2 span + 1 cells adds its candidates. Measured (2026-12-17, one thread, docs/performance.md): the
  // screen's bed then gets 2.6 mm cells, with half the candidates of 4 mm ones and a 15 % cheaper search;
  // the bench's equal numbers per class keep cells of 2 R_max + skin (a line cost of 5 made them 3.1 mm
  // and the search 4 % dearer).
  constexpr double kLineCost = 16.0;
  double best = h_min, best_cost = std::numeric_limits<double>::max();
  constexpr int kSizes = 12;
  for (int k = 0; k <= kSizes; ++k) {
    const double h = h_min * std::pow(h_max / h_min, static_cast<double>(k) / kSizes);
    double cost = 0;
    for (double ri : r) {
      const double span = std::ceil((2.0 * ri + skin) / h);
      const double side = 2.0 * span + 1.0;
      cost += side * side * (kLineCost + side * density * h * h * h);
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = h;
    }
  }
  return best;
}

int NeighborList::cell_of(const Grid& g, const Vec3& x) const {
  const double c[3] = {x.x, x.y, x.z};
  int idx[3];
  for (int d = 0; d < 3; ++d) {
    int k = static_cast<int>(std::floor((c[d] - g.lo[d]) / g.size[d]));
    idx[d] = std::clamp(k, 0, g.n[d] - 1);
  }
  // Y slowest: slot ranges given to threads are then slabs across the deck, with few pairs between them.
  return (idx[1] * g.n[2] + idx[2]) * g.n[0] + idx[0];
}

void NeighborList::spatial_order(const Particles& p, std::span<const std::uint8_t> dead,
                                 const Periodicity& box, double skin, std::vector<std::uint32_t>& order) {
  // Ordering cells as large as the longest interaction: the spheres of one cell and its neighbours are
  // then close in memory for every size.
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const Grid g = make_grid(p, dead, box, 2.0 * rmax + skin);
  const int ncell = g.n[0] * g.n[1] * g.n[2];
  const std::size_t n = p.size();
  cell_.resize(n);
  cell_count_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_[i] = (!dead.empty() && dead[i]) ? ncell : cell_of(g, p.x[i]);
    ++cell_count_[cell_[i]];
  }
  cell_start_.assign(ncell + 2, 0);
  for (int c = 0; c <= ncell; ++c) cell_start_[c + 1] = cell_start_[c] + cell_count_[c];
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[cell_start_[cell_[i]]++] = static_cast<std::uint32_t>(i);
}

void NeighborList::build(const Particles& p, const Periodicity& box, double skin, int threads,
                         std::size_t owned) {
  ++builds_;
  skin_ = skin;
  const std::size_t n = p.size();
  owned = std::min(owned, n);
  // Cells searched as far as each sphere reaches (docs/performance.md, "Polydisperse cell search"), of the
  // size that costs least for this size distribution: in a bed of 1-5 mm spheres cells sized for two 5 mm
  // spheres hold dozens of 1 mm ones (every sphere tested all of 27 such cells), while cells sized for two
  // 1 mm spheres make a 5 mm one visit hundreds of them.
  const Grid g = make_grid(p, {}, box, search_cell_size(p, skin));
  const int ncell = g.n[0] * g.n[1] * g.n[2];
  // Particles grouped by cell (ascending slot within a cell) with one array of ncell + 1 entries, the
  // grid being fine: counts, then their running sum (each cell's end), then filled backwards from the ends.
  cell_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_[i] = cell_of(g, p.x[i]);
    ++cell_start_[cell_[i]];
  }
  for (int c = 1; c <= ncell; ++c) cell_start_[c] += cell_start_[c - 1];
  members_.resize(n);
  const std::uint32_t* __restrict members = members_.data();
  for (std::size_t i = n; i-- > 0;) members_[--cell_start_[cell_[i]]] = static_cast<std::uint32_t>(i);

  // The cells within `reach` of cell k along axis d, each once (a periodic axis of few cells would
  // otherwise repeat them), with the gap between the two cells along d (0 for k and its neighbours).
  struct AxisCell {
    int m;
    double gap;
  };
  auto axis_cells = [&](int d, int k, double reach, std::vector<AxisCell>& out) {
    out.clear();
    const bool per = d < 2 && g.periodic[d];
    const int span = static_cast<int>(std::ceil(reach / g.size[d]));
    if (per && 2 * span + 1 >= g.n[d]) {  // the whole periodic axis, each cell at its nearest image
      for (int m = 0; m < g.n[d]; ++m) {
        const int o = std::min((m - k + g.n[d]) % g.n[d], (k - m + g.n[d]) % g.n[d]);
        out.push_back({m, std::max(0, o - 1) * g.size[d]});
      }
      return;
    }
    for (int o = -span; o <= span; ++o) {
      int m = k + o;
      if (per)
        m = (m + g.n[d]) % g.n[d];
      else if (m < 0 || m >= g.n[d])
        continue;
      out.push_back({m, std::max(0, std::abs(o) - 1) * g.size[d]});
    }
  };

  // Each pair is found by, and listed under, its larger sphere (equal radii: the larger id), which
  // searches only as far as a partner no larger than itself can be: 2 R_i + skin.
  // Rows are independent: each thread builds those of a contiguous range of spheres into its own part,
  // and the parts are joined in order, so the list is the same for any thread count.
  offsets_.assign(n + 1, 0);
  const int parts = std::max(1, threads);
  parts_.resize(static_cast<std::size_t>(parts));
#pragma omp parallel for num_threads(parts) schedule(static, 1)
  for (int t = 0; t < parts; ++t) {
    std::vector<std::uint32_t>& out = parts_[static_cast<std::size_t>(t)];
    out.clear();
    std::vector<AxisCell> ay, az;
    // Local copies of the arrays: the compiler cannot know that the output does not alias them, and
    // would reload each pointer per candidate.
    const double* __restrict radius = p.radius.data();
    const std::uint64_t* __restrict id = p.id.data();
    const Vec3* __restrict x = p.x.data();
    const std::uint32_t* __restrict start = cell_start_.data();
    const std::size_t lo = n * t / parts, hi = n * (t + 1) / parts;
    std::size_t k = 0;  // entries written to out, which is kept at least one cell's members longer
    for (std::size_t i = lo; i < hi; ++i) {
      const int c = cell_[i];
      const int cx = c % g.n[0], cz = (c / g.n[0]) % g.n[2], cy = c / (g.n[0] * g.n[2]);
      const double ri = radius[i];
      const std::uint64_t idi = id[i];
      // A ghost row takes no ghost partner: slots at or beyond `limit` are skipped.
      const std::uint32_t limit = static_cast<std::uint32_t>(i >= owned ? owned : n);
      const double reach = 2.0 * ri + skin;
      axis_cells(1, cy, reach, ay);
      axis_cells(2, cz, reach, az);
      const std::size_t first = k;
      const Vec3 xi = x[i];
      for (const AxisCell& b : ay)
        for (const AxisCell& a : az) {
          const double gap2 = b.gap * b.gap + a.gap * a.gap;
          if (gap2 >= reach * reach) continue;
          // Along X (fastest in the cell index) the cells in reach of this line of cells are consecutive,
          // and so are their members: one run of candidates, or two where the run wraps round a periodic
          // X, rather than a loop per cell (a cell holds ~3 candidates; the base case's search cost 14 %
          // less so, and smaller cells, which halve the candidates, then pay: docs/performance.md). Cells
          // cx +- o with o <= o_max are those not wholly beyond reach (a few more when the reach is a whole
          // number of cells: their candidates fail the distance test).
          const int o_max = 1 + static_cast<int>(std::sqrt(reach * reach - gap2) / g.size[0]);
          int runs[2][2];
          int nruns = 1;
          if (2 * o_max + 1 >= g.n[0]) {
            runs[0][0] = 0, runs[0][1] = g.n[0];
          } else if (!g.periodic[0]) {
            runs[0][0] = std::max(0, cx - o_max), runs[0][1] = std::min(g.n[0], cx + o_max + 1);
          } else {
            const int from = cx - o_max, to = cx + o_max + 1;  // within (-n, 2n)
            runs[0][0] = std::max(0, from), runs[0][1] = std::min(g.n[0], to);
            if (from < 0) runs[1][0] = g.n[0] + from, runs[1][1] = g.n[0], nruns = 2;
            if (to > g.n[0]) runs[1][0] = 0, runs[1][1] = to - g.n[0], nruns = 2;
          }
          for (int r = 0; r < nruns; ++r) {
            const int line = (b.m * g.n[2] + a.m) * g.n[0];
            const std::uint32_t s0 = start[line + runs[r][0]], s1 = start[line + runs[r][1]];
            if (out.size() < k + (s1 - s0))
              out.resize(std::max<std::size_t>(2 * out.size(), k + (s1 - s0) + 64));
            std::uint32_t* __restrict dst = out.data();
            // Without branches: which candidate is kept is as good as random, and a mispredicted branch
            // costs more than the store.
            for (std::uint32_t s = s0; s < s1; ++s) {
              const std::uint32_t j = members[s];
              const double rj = radius[j];
              // The smaller sphere, of two equal ones the smaller id (else listed under j, or i itself);
              // & rather than && and ||, which the compiler would make branches of.
              const unsigned below = static_cast<unsigned>(rj < ri) |
                                     (static_cast<unsigned>(rj == ri) & static_cast<unsigned>(id[j] < idi));
              const double cut = ri + rj + skin;
              const unsigned near = static_cast<unsigned>(norm2(box.wrap(xi - x[j])) < cut * cut);
              dst[k] = j;
              k += below & near & static_cast<unsigned>(j < limit);
            }
          }
        }
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(first),
                out.begin() + static_cast<std::ptrdiff_t>(k));  // ascending j: history lookup by bisection
      offsets_[i + 1] = static_cast<std::uint32_t>(k);          // within the part; shifted below
    }
    out.resize(k);
  }
  std::size_t total = 0;
  for (int t = 0; t < parts; ++t) {
    const std::size_t lo = n * t / parts, hi = n * (t + 1) / parts;
    for (std::size_t i = lo; i < hi; ++i) offsets_[i + 1] += static_cast<std::uint32_t>(total);
    total += parts_[static_cast<std::size_t>(t)].size();
  }
  neighbor_.resize(total);
  owner_.resize(neighbor_.size());
  // Joined on the threads too: filling the owners row by row costs a mispredicted loop exit per row.
#pragma omp parallel for num_threads(parts) schedule(static, 1)
  for (int t = 0; t < parts; ++t) {
    const std::size_t lo = n * t / parts, hi = n * (t + 1) / parts;
    const auto& part = parts_[static_cast<std::size_t>(t)];
    std::copy(part.begin(), part.end(), neighbor_.begin() + offsets_[lo]);
    for (std::size_t i = lo; i < hi; ++i)
      for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) owner_[k] = static_cast<std::uint32_t>(i);
  }
  history_.assign(neighbor_.size(), {});
  touching_.assign(neighbor_.size(), 0);
  x_build_.assign(p.x.begin(), p.x.end());
}

void NeighborList::touching_pairs(std::vector<TouchingPair>& out) const {
  out.clear();
  const std::size_t n = offsets_.empty() ? 0 : offsets_.size() - 1;
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k)
      if (touching_[k]) out.push_back({static_cast<std::uint32_t>(i), neighbor_[k], history_[k].xi});
}

void NeighborList::restore_pairs(std::span<const TouchingPair> pairs,
                                 std::span<const std::uint32_t> new_of_old) {
  // The entry of b in row a, or none.
  auto find = [&](std::uint32_t a, std::uint32_t b) -> std::ptrdiff_t {
    const auto begin = neighbor_.begin() + offsets_[a], end = neighbor_.begin() + offsets_[a + 1];
    const auto it = std::lower_bound(begin, end, b);
    return it != end && *it == b ? it - neighbor_.begin() : -1;
  };
  for (const TouchingPair& e : pairs) {
    const std::uint32_t a = new_of_old[e.i], b = new_of_old[e.j];
    if (a == kRemoved || b == kRemoved) continue;
    // Renumbering can move the pair into b's row (equal radii, now in the other slot order); its
    // displacement is then the opposite one.
    std::ptrdiff_t slot = find(a, b);
    Vec3 xi = e.xi;
    if (slot < 0) {
      slot = find(b, a);
      xi = -xi;
    }
    if (slot >= 0) {
      history_[static_cast<std::size_t>(slot)].xi = xi;
      touching_[static_cast<std::size_t>(slot)] = 1;
    }
  }
}

void NeighborList::restore_pairs_by_id(std::span<const IdPair> pairs, std::span<const std::uint64_t> ids) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> slot_of(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) slot_of[k] = {ids[k], static_cast<std::uint32_t>(k)};
  std::sort(slot_of.begin(), slot_of.end());
  auto slot = [&](std::uint64_t id) {
    const auto it = std::lower_bound(slot_of.begin(), slot_of.end(), std::pair{id, std::uint32_t{0}});
    return it != slot_of.end() && it->first == id ? it->second : kRemoved;
  };
  std::vector<TouchingPair> by_slot;
  by_slot.reserve(pairs.size());
  for (const IdPair& e : pairs) {
    const std::uint32_t a = slot(e.a), b = slot(e.b);
    if (a != kRemoved && b != kRemoved) by_slot.push_back({a, b, e.xi});
  }
  std::vector<std::uint32_t> same(ids.size());
  for (std::size_t k = 0; k < same.size(); ++k) same[k] = static_cast<std::uint32_t>(k);
  restore_pairs(by_slot, same);
}

std::size_t NeighborList::memory_bytes() const {
  return offsets_.capacity() * sizeof(std::uint32_t) +
         (neighbor_.capacity() + owner_.capacity()) * sizeof(std::uint32_t) +
         history_.capacity() * sizeof(TangentialHistory) + touching_.capacity() +
         x_build_.capacity() * sizeof(Vec3) +
         (cell_start_.capacity() + cell_count_.capacity() + members_.capacity()) * sizeof(std::uint32_t) +
         cell_.capacity() * sizeof(int) + [&] {
           std::size_t b = 0;
           for (const auto& part : parts_) b += part.capacity() * sizeof(std::uint32_t);
           return b;
         }();
}

}  // namespace sift::dem
