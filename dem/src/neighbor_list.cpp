#include "sift/dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sift::dem {

NeighborList::Grid NeighborList::make_grid(const Particles& p, std::span<const std::uint8_t> dead,
                                           const Periodicity& box, double skin, double max_radius) const {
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
  // Cells at least as large as the longest interaction (two largest radii plus the skin), enlarged when
  // a few stray particles would make the grid much larger than the particle count.
  double cell = 2.0 * max_radius + skin;
  const double limit = 4.0 * static_cast<double>(p.size()) + 64.0;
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
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const Grid g = make_grid(p, dead, box, skin, rmax);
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

void NeighborList::build(const Particles& p, const Periodicity& box, double skin, int threads) {
  ++builds_;
  skin_ = skin;
  const std::size_t n = p.size();
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const Grid g = make_grid(p, {}, box, skin, rmax);
  const int ncell = g.n[0] * g.n[1] * g.n[2];
  cell_.resize(n);
  cell_count_.assign(ncell, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_[i] = cell_of(g, p.x[i]);
    ++cell_count_[cell_[i]];
  }
  cell_start_.assign(ncell + 1, 0);
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] = cell_start_[c] + cell_count_[c];
  std::vector<std::uint32_t> members(n);  // particles grouped by cell
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[fill[cell_[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Neighbouring cells along each axis, without repeats when a periodic axis has fewer than 3 cells.
  auto axis_neighbors = [&](int d, int k, int out[3]) {
    int count = 0;
    for (int o = -1; o <= 1; ++o) {
      int m = k + o;
      const bool per = d < 2 && g.periodic[d];
      if (per)
        m = (m + g.n[d]) % g.n[d];
      else if (m < 0 || m >= g.n[d])
        continue;
      bool seen = false;
      for (int q = 0; q < count; ++q) seen |= out[q] == m;
      if (!seen) out[count++] = m;
    }
    return count;
  };

  // Rows are independent: each thread builds those of a contiguous range of spheres into its own part,
  // and the parts are joined in order, so the list is the same for any thread count.
  offsets_.assign(n + 1, 0);
  const int parts = std::max(1, threads);
  parts_.resize(static_cast<std::size_t>(parts));
#pragma omp parallel for num_threads(parts) schedule(static, 1)
  for (int t = 0; t < parts; ++t) {
    std::vector<std::uint32_t>& out = parts_[static_cast<std::size_t>(t)];
    out.clear();
    const std::size_t lo = n * t / parts, hi = n * (t + 1) / parts;
    for (std::size_t i = lo; i < hi; ++i) {
      const int c = cell_[i];
      const int cx = c % g.n[0], cz = (c / g.n[0]) % g.n[2], cy = c / (g.n[0] * g.n[2]);
      int nx[3], ny[3], nz[3];
      const int kx = axis_neighbors(0, cx, nx), ky = axis_neighbors(1, cy, ny),
                kz = axis_neighbors(2, cz, nz);
      const std::size_t first = out.size();
      const double ri = p.radius[i];
      for (int a = 0; a < kz; ++a)
        for (int b = 0; b < ky; ++b)
          for (int e = 0; e < kx; ++e) {
            const int cell = (ny[b] * g.n[2] + nz[a]) * g.n[0] + nx[e];
            for (std::uint32_t s = cell_start_[cell]; s < cell_start_[cell + 1]; ++s) {
              const std::uint32_t j = members[s];
              if (j <= i) continue;
              const double cut = ri + p.radius[j] + skin;
              if (norm2(box.wrap(p.x[i] - p.x[j])) < cut * cut) out.push_back(j);
            }
          }
      std::sort(out.begin() + first, out.end());                 // ascending j: history lookup by bisection
      offsets_[i + 1] = static_cast<std::uint32_t>(out.size());  // within the part; shifted below
    }
  }
  std::size_t total = 0;
  for (int t = 0; t < parts; ++t) {
    const std::size_t lo = n * t / parts, hi = n * (t + 1) / parts;
    for (std::size_t i = lo; i < hi; ++i) offsets_[i + 1] += static_cast<std::uint32_t>(total);
    total += parts_[static_cast<std::size_t>(t)].size();
  }
  neighbor_.resize(total);
  for (int t = 0; t < parts; ++t) {
    const std::size_t lo = n * t / parts;
    const auto& part = parts_[static_cast<std::size_t>(t)];
    std::copy(part.begin(), part.end(), neighbor_.begin() + offsets_[lo]);
  }
  owner_.resize(neighbor_.size());
  for (std::size_t i = 0; i < n; ++i)
    std::fill(owner_.begin() + offsets_[i], owner_.begin() + offsets_[i + 1], static_cast<std::uint32_t>(i));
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
  for (const TouchingPair& e : pairs) {
    std::uint32_t a = new_of_old[e.i], b = new_of_old[e.j];
    if (a == kRemoved || b == kRemoved) continue;
    Vec3 xi = e.xi;
    if (a > b) {  // the pair is now stored under the other sphere: its displacement is the opposite
      std::swap(a, b);
      xi = -xi;
    }
    const auto begin = neighbor_.begin() + offsets_[a], end = neighbor_.begin() + offsets_[a + 1];
    const auto it = std::lower_bound(begin, end, b);
    if (it != end && *it == b) {
      const auto slot = static_cast<std::size_t>(it - neighbor_.begin());
      history_[slot].xi = xi;
      touching_[slot] = 1;
    }
  }
}

std::size_t NeighborList::memory_bytes() const {
  return offsets_.capacity() * sizeof(std::uint32_t) +
         (neighbor_.capacity() + owner_.capacity()) * sizeof(std::uint32_t) +
         history_.capacity() * sizeof(TangentialHistory) + touching_.capacity() +
         x_build_.capacity() * sizeof(Vec3) +
         (cell_start_.capacity() + cell_count_.capacity()) * sizeof(std::uint32_t) +
         cell_.capacity() * sizeof(int) + [&] {
           std::size_t b = 0;
           for (const auto& part : parts_) b += part.capacity() * sizeof(std::uint32_t);
           return b;
         }();
}

}  // namespace sift::dem
