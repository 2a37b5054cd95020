#pragma once
// Domain decomposition of an engine's spheres into slabs along Y (docs/parallel.md). Part r owns the
// spheres whose centre lies in [bounds[r], bounds[r + 1]) (the first and last slab of an open domain reach
// to -inf and +inf) and mirrors, as ghosts, the spheres of its two neighbours that lie within the halo
// H = 2 R_max + skin of its boundaries: every pair that can touch before the next rebuild then has both
// spheres on the part of each of them. A pair across a boundary is computed on both parts, in the same
// orientation and from the same bits, so the two get the same force with opposite signs and keep the
// same tangential history; nothing is sent back. Spheres change owner at rebuilds only, taking their whole
// state (deck histories included) and their pairs' histories with them.
#include <cstdint>
#include <vector>

#include "sift/dem/neighbor_list.hpp"
#include "sift/dem/particles.hpp"
#include "sift/dem/transport.hpp"

namespace sift::dem {

class SlabDecomposition {
 public:
  /// bounds: size + 1 increasing slab edges along Y (bounds.front() = 0, bounds.back() = period_y for a
  /// periodic domain). Throws core::InputError when the bounds do not fit the transport's part count.
  SlabDecomposition(Transport& transport, std::vector<double> bounds, double period_y);

  int rank() const { return transport_.rank(); }
  int parts() const { return transport_.size(); }
  Transport& transport() { return transport_; }
  const std::vector<double>& bounds() const { return bounds_; }
  /// The part whose slab holds y.
  int owner_of(double y) const;
  /// The neighbouring part on `side` (-1: lower, +1: upper), or -1 when there is none.
  int neighbor(int side) const;
  /// New slab edges (the same on every part), used from the next rebuild on; validated as in the
  /// constructor. A sphere must still move to a neighbour at most: keep each new interior edge strictly
  /// between the old edges on either side of it.
  void set_bounds(std::vector<double> bounds);

  /// At a rebuild, collective. `p` holds this part's own spheres only (no ghosts, no dead slots) and
  /// `pairs` the touching pairs they have. Spheres outside this part's slab go to their owner with the
  /// pairs that name them; arriving ones are appended to `p` and their pairs to `pairs`.
  void migrate(Particles& p, std::vector<IdPair>& pairs);
  /// At a rebuild after migrate(), collective: appends to `p` the ghosts of this part (the neighbours'
  /// spheres within the halo of its boundaries) and records which own spheres each neighbour mirrors.
  /// Throws core::InputError when a slab is thinner than two halos (2 (2 R_max + skin)).
  void mirror(Particles& p, double skin);
  /// Every step between rebuilds, collective: the ghosts' positions, velocities and spins from their
  /// owners. Returns the largest ghost speed squared (the pruned list's bound must cover ghosts too).
  double refresh(Particles& p);

  /// Collective: part 0 gets every part's bytes in rank order, the others an empty list.
  std::vector<std::vector<std::byte>> gather(const std::vector<std::byte>& mine);
  /// Collective: every part gets part 0's `bytes` (the others' are replaced).
  void broadcast(std::vector<std::byte>& bytes);
  /// The ids of the own spheres the last migrate() sent to the lower (side 0) and upper (side 1)
  /// neighbour, in increasing order: what travels with a sphere outside the engine (the screen's attempt
  /// state) follows them.
  const std::vector<std::uint64_t>& emigrants(int side) const { return emigrants_[side]; }

  std::size_t owned() const { return owned_; }
  std::size_t ghosts() const { return ghosts_; }
  /// Bytes this part sent in the last refresh() (ghost traffic per step).
  std::size_t refresh_bytes() const { return refresh_bytes_; }

 private:
  void check_bounds() const;
  Transport& transport_;
  std::vector<double> bounds_;
  double period_y_;
  std::size_t owned_ = 0, ghosts_ = 0;
  std::vector<std::uint32_t> send_[2];  // own slots mirrored by the lower (0) and upper (1) neighbour
  std::size_t recv_count_[2] = {0, 0};  // ghosts received from the lower (0) and upper (1) neighbour
  std::vector<std::uint64_t> emigrants_[2];
  std::vector<std::byte> out_, in_;  // scratch
  std::size_t refresh_bytes_ = 0;
};

}  // namespace sift::dem
