#pragma once
// Verlet neighbour lists built from linked cells. A half list: each pair appears once, in the row of its
// larger sphere (of two equal ones, the larger id), with what the pair loop needs per entry (the other
// sphere j, whether the pair touches, the contact's tangential history). Built when some particle has moved
// more than half the skin since the last build; histories of touching pairs are carried into the new list,
// through any reordering of the particles.
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "sift/dem/mindlin_tangential.hpp"
#include "sift/dem/particles.hpp"

namespace sift::dem {

/// Periodic lengths of the domain (0: not periodic). X and Y may be periodic; Z never is.
struct Periodicity {
  double x = 0, y = 0;

  /// Minimum image of a separation. Selects rather than branches (the kick-drift runs it in SIMD lanes):
  /// along a direction that is not periodic the length is 0 and both shifts are by 0.
  Vec3 wrap(Vec3 d) const {
    d.x = image(d.x, x);
    d.y = image(d.y, y);
    return d;
  }
  /// Brings a position into the primary cell [0, x) x [0, y) along the periodic directions, without
  /// branches as wrap() (the quotient is taken by a period of 1 where there is none, and not used).
  void wrap_position(Vec3& p) const { p = wrapped(p); }
  Vec3 wrapped(Vec3 p) const {
    p.x = into_cell(p.x, x);
    p.y = into_cell(p.y, y);
    return p;
  }

 private:
  static double image(double d, double period) {
    const double up = d + period, down = d - period;
    return d > 0.5 * period ? down : (d < -0.5 * period ? up : d);
  }
  static double into_cell(double c, double period) {
    const double inside = c - period * std::floor(c / (period > 0 ? period : 1.0));
    return (period > 0) & ((c < 0) | (c >= period)) ? inside : c;
  }
};

/// A touching pair named by particle ids, so that it survives renumbering and can move between the
/// parts of a decomposed engine (slab_decomposition.hpp).
struct IdPair {
  std::uint64_t a, b;
  Vec3 xi;  // tangential displacement of a relative to b
};

class NeighborList {
 public:
  /// Slot order that sorts the live particles by cell (dead slots last, flagged in `dead`).
  void spatial_order(const Particles& p, std::span<const std::uint8_t> dead, const Periodicity& box,
                     double skin, std::vector<std::uint32_t>& order);

  /// Builds the list for the particles as they are now (all live), on `threads` OpenMP threads (the
  /// list is the same for any number). Slots from `owned` on are ghosts (slab_decomposition.hpp): their
  /// pairs with each other are left out. A pair is listed under its larger sphere, of two equal ones
  /// under the larger id: an order of the spheres themselves, so that two parts that both hold a pair
  /// list it the same way round.
  void build(const Particles& p, const Periodicity& box, double skin, int threads = 1,
             std::size_t owned = static_cast<std::size_t>(-1));

  /// A touching pair and its tangential history, to carry through a rebuild.
  struct TouchingPair {
    std::uint32_t i, j;
    Vec3 xi;
  };
  /// The touching pairs of the current list (slots as they are now).
  void touching_pairs(std::vector<TouchingPair>& out) const;
  /// Gives the rebuilt list the histories of `pairs`, whose slot s is now slot new_of_old[s] (kRemoved
  /// for particles that are gone).
  void restore_pairs(std::span<const TouchingPair> pairs, std::span<const std::uint32_t> new_of_old);
  static constexpr std::uint32_t kRemoved = 0xffffffffu;
  /// The same for pairs named by particle id (`ids`: the id of each slot now); pairs of ids not held
  /// are skipped.
  void restore_pairs_by_id(std::span<const IdPair> pairs, std::span<const std::uint64_t> ids);

  /// Whether slot i, now at x, has moved more than half the skin since the build.
  bool moved_too_far(std::size_t i, const Vec3& x, const Periodicity& box) const {
    return i >= x_build_.size() || norm2(box.wrap(x - x_build_[i])) > half_skin_squared();
  }
  /// The same test spelt out for a loop over slots: each slot's position at the build, and the bound on
  /// the squared displacement.
  std::span<const Vec3> build_positions() const { return x_build_; }
  double half_skin_squared() const { return 0.25 * skin_ * skin_; }

  std::size_t pairs() const { return neighbor_.size(); }
  std::span<const std::uint32_t> offsets() const { return offsets_; }
  std::span<const std::uint32_t> neighbors() const { return neighbor_; }
  /// Per entry, the sphere i of its row (so that entries can be processed as one flat run).
  std::span<const std::uint32_t> owners() const { return owner_; }
  std::span<TangentialHistory> history() { return history_; }
  std::span<const TangentialHistory> history() const { return history_; }
  std::span<std::uint8_t> touching() { return touching_; }
  std::span<const std::uint8_t> touching() const { return touching_; }
  std::size_t builds() const { return builds_; }
  std::size_t memory_bytes() const;

 private:
  struct Grid {
    double lo[3], size[3];
    int n[3];
    bool periodic[2];
  };
  Grid make_grid(const Particles& p, std::span<const std::uint8_t> dead, const Periodicity& box,
                 double min_cell) const;

  int cell_of(const Grid& g, const Vec3& x) const;
  /// The search cell edge, between 2 R_min + skin and 2 R_max + skin, that minimises the estimated cost
  /// of the row search over this size distribution.
  static double search_cell_size(const Particles& p, double skin);

  std::vector<std::uint32_t> offsets_, neighbor_, owner_;
  std::vector<TangentialHistory> history_;
  std::vector<std::uint8_t> touching_;
  std::vector<Vec3> x_build_;
  double skin_ = 0;
  std::size_t builds_ = 0;
  // scratch reused across builds
  std::vector<std::uint32_t> cell_start_, cell_count_, members_;
  std::vector<int> cell_;
  std::vector<std::vector<std::uint32_t>> parts_;  // per thread: its rows' entries
};

}  // namespace sift::dem
