#include "sift/dem/slab_decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "sift/core/errors.hpp"
#include "sift/dem/state_io.hpp"

namespace sift::dem {
namespace {

// A sphere's whole state, one field of each of its arrays after another: whatever Particles holds moves.
void pack_sphere(StateWriter& w, Particles& p, std::size_t i) {
  p.for_each_array([&](auto& a) { w.put(a[i]); });
}
void unpack_sphere(StateReader& r, Particles& p) {
  p.for_each_array(
      [&](auto& a) { a.push_back(r.template get<typename std::decay_t<decltype(a)>::value_type>()); });
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

SlabDecomposition::SlabDecomposition(Transport& transport, std::vector<double> bounds, double period_y)
    : transport_(transport), bounds_(std::move(bounds)), period_y_(period_y) {
  check_bounds();
}

void SlabDecomposition::set_bounds(std::vector<double> bounds) {
  bounds_ = std::move(bounds);
  check_bounds();
}

void SlabDecomposition::check_bounds() const {
  const int n = transport_.size();
  if (bounds_.size() != static_cast<std::size_t>(n) + 1)
    throw core::InputError("slab bounds", std::to_string(bounds_.size()) + " edges",
                           std::to_string(n + 1) + " edges for " + std::to_string(n) + " parts");
  for (std::size_t k = 1; k < bounds_.size(); ++k)
    if (!(bounds_[k] > bounds_[k - 1]))
      throw core::InputError("slab bounds", number(bounds_[k]),
                             "increasing edges (after " + number(bounds_[k - 1]) + ")");
  if (period_y_ > 0 && (bounds_.front() != 0.0 || bounds_.back() != period_y_))
    throw core::InputError("slab bounds", number(bounds_.front()) + " .. " + number(bounds_.back()),
                           "0 .. the periodic length " + number(period_y_) + " m");
}

int SlabDecomposition::owner_of(double y) const {
  if (period_y_ > 0) y -= period_y_ * std::floor(y / period_y_);
  // Interior edges only: the end slabs of an open domain reach to -inf and +inf.
  const auto first = bounds_.begin() + 1, last = bounds_.end() - 1;
  return static_cast<int>(std::upper_bound(first, last, y) - first);
}

int SlabDecomposition::neighbor(int side) const {
  const int n = parts(), r = rank() + side;
  if (n == 1) return -1;
  if (period_y_ > 0) return (r + n) % n;
  return r >= 0 && r < n ? r : -1;
}

void SlabDecomposition::migrate(Particles& p, std::vector<IdPair>& pairs) {
  const int me = rank(), lower = neighbor(-1), upper = neighbor(+1);
  std::vector<std::uint8_t> leaves(p.size(), 0);
  std::vector<std::uint64_t> gone[2];  // ids leaving to the lower (0) and upper (1) neighbour
  StateWriter out[2];
  std::uint64_t count[2] = {0, 0};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int o = owner_of(p.x[i].y);
    if (o == me) continue;
    // A sphere moves less than half the skin between rebuilds, and a slab is wider than that: it can only
    // have crossed into a neighbour's slab.
    const int side = o == lower ? 0 : o == upper ? 1 : -1;
    if (side < 0)
      throw core::RuntimeFailure("sphere " + std::to_string(p.id[i]) + " at y = " + number(p.x[i].y) +
                                 " m moved past a neighbouring slab between two rebuilds");
    leaves[i] = 1;
    ++count[side];
    gone[side].push_back(p.id[i]);
  }
  for (int side = 0; side < 2; ++side) {
    out[side].put(count[side]);
    std::sort(gone[side].begin(), gone[side].end());
    emigrants_[side] = gone[side];
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    if (leaves[i]) pack_sphere(out[owner_of(p.x[i].y) == lower ? 0 : 1], p, i);
  // The histories of the leaving spheres' pairs go with them (this part keeps its copies: the partner
  // that stays here sees the leaver as a ghost now, and the pair is computed on both parts).
  for (int side = 0; side < 2; ++side) {
    std::vector<IdPair> sent;
    for (const IdPair& e : pairs)
      if (std::binary_search(gone[side].begin(), gone[side].end(), e.a) ||
          std::binary_search(gone[side].begin(), gone[side].end(), e.b))
        sent.push_back(e);
    out[side].put_vector(sent);
  }
  p.compact(leaves);
  // Upwards first, then downwards: the same order on every part.
  for (int dir = 0; dir < 2; ++dir) {
    const int to = dir == 0 ? upper : lower, from = dir == 0 ? lower : upper;
    transport_.exchange(to, out[dir == 0 ? 1 : 0].bytes(), from, in_);
    if (from < 0) continue;
    StateReader r(in_);
    const auto n = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < n; ++k) unpack_sphere(r, p);
    const auto arrived = r.get_vector<IdPair>();
    pairs.insert(pairs.end(), arrived.begin(), arrived.end());
  }
}

void SlabDecomposition::mirror(Particles& p, double skin) {
  owned_ = p.size();
  ghosts_ = 0;
  recv_count_[0] = recv_count_[1] = 0;
  send_[0].clear();
  send_[1].clear();
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const double halo = 2.0 * transport_.max(rmax) + skin;
  const int me = rank(), n = parts(), lower = neighbor(-1), upper = neighbor(+1);
  if (n == 1) return;
  // Ghosts come from the two neighbours only, and a sphere is mirrored to a neighbour once: every slab
  // with an edge on both sides must be at least two halos wide.
  for (int r = 0; r < n; ++r) {
    const bool open_end = period_y_ <= 0 && (r == 0 || r == n - 1);
    const double width = bounds_[r + 1] - bounds_[r];
    if (!open_end && width < 2.0 * halo)
      throw core::InputError(
          "slab " + std::to_string(r) + " width", number(width * 1e3) + " mm",
          ">= 2 (2 R_max + skin) = " + number(2e3 * halo) + " mm: use fewer parts, or a longer domain");
  }
  const double lo = bounds_[me], hi = bounds_[me + 1];
  for (std::size_t i = 0; i < owned_; ++i) {
    double y = p.x[i].y;
    if (period_y_ > 0) y -= period_y_ * std::floor(y / period_y_);
    if (lower >= 0 && y - lo < halo) send_[0].push_back(static_cast<std::uint32_t>(i));
    if (upper >= 0 && hi - y < halo) send_[1].push_back(static_cast<std::uint32_t>(i));
  }
  for (int dir = 0; dir < 2; ++dir) {
    const int to = dir == 0 ? upper : lower, from = dir == 0 ? lower : upper;
    const auto& list = send_[dir == 0 ? 1 : 0];
    StateWriter w;
    w.put<std::uint64_t>(list.size());
    for (std::uint32_t i : list) pack_sphere(w, p, i);
    transport_.exchange(to, w.bytes(), from, in_);
    if (from < 0) continue;
    StateReader r(in_);
    const auto count = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < count; ++k) unpack_sphere(r, p);
    recv_count_[dir] = count;  // dir 0 received from the lower neighbour, dir 1 from the upper
  }
  ghosts_ = recv_count_[0] + recv_count_[1];
}

std::vector<std::vector<std::byte>> SlabDecomposition::gather(const std::vector<std::byte>& mine) {
  std::vector<std::vector<std::byte>> all;
  if (rank() != 0) {
    transport_.exchange(0, mine, -1, in_);
    return all;
  }
  all.push_back(mine);
  for (int r = 1; r < parts(); ++r) {
    transport_.exchange(-1, {}, r, in_);
    all.push_back(in_);
  }
  return all;
}

void SlabDecomposition::broadcast(std::vector<std::byte>& bytes) {
  if (rank() == 0) {
    for (int r = 1; r < parts(); ++r) transport_.exchange(r, bytes, -1, in_);
  } else {
    transport_.exchange(-1, {}, 0, bytes);
  }
}

double SlabDecomposition::refresh(Particles& p) {
  refresh_bytes_ = 0;
  double max_v2 = 0;
  if (parts() == 1) return 0;
  const int lower = neighbor(-1), upper = neighbor(+1);
  std::size_t slot = owned_;
  for (int dir = 0; dir < 2; ++dir) {
    const int to = dir == 0 ? upper : lower, from = dir == 0 ? lower : upper;
    const auto& list = send_[dir == 0 ? 1 : 0];
    out_.resize(list.size() * 3 * sizeof(Vec3));
    auto* o = reinterpret_cast<Vec3*>(out_.data());
    for (std::uint32_t i : list) {
      *o++ = p.x[i];
      *o++ = p.v[i];
      *o++ = p.w[i];
    }
    refresh_bytes_ += out_.size();
    transport_.exchange(to, out_, from, in_);
    if (from < 0) continue;
    if (in_.size() != recv_count_[dir] * 3 * sizeof(Vec3))
      throw core::RuntimeFailure("ghost refresh: a neighbour sent " + std::to_string(in_.size()) +
                                 " bytes for " + std::to_string(recv_count_[dir]) + " ghosts");
    const auto* g = reinterpret_cast<const Vec3*>(in_.data());
    for (std::size_t k = 0; k < recv_count_[dir]; ++k, ++slot) {
      p.x[slot] = *g++;
      p.v[slot] = *g++;
      p.w[slot] = *g++;
      p.load[slot].clear();
      max_v2 = std::max(max_v2, norm2(p.v[slot]));
    }
  }
  return max_v2;
}

}  // namespace sift::dem
