#pragma once
// A point where a sphere touches a deck feature (face, hole wall, rim edge, corner, back wall), in the
// deck frame. Each touching feature yields exactly one DeckTouch; `feature` is a key that stays the same
// while the sphere keeps touching that feature, so the contact's tangential history can follow it.
#include <cstdint>

#include "sift/core/vec3.hpp"

namespace sift::dem {

using core::Vec3;

struct DeckTouch {
  Vec3 normal;         // unit, from the deck surface towards the sphere centre
  double overlap = 0;  // xi_n = R - distance(centre, feature) > 0
  std::int64_t feature = 0;
};

inline constexpr int kMaxDeckTouches = 8;

/// Feature keys shared by all decks. Walls of hole (i, j) have keys >= kFirstHoleFeature.
inline constexpr std::int64_t kTopFace = 1;
inline constexpr std::int64_t kBottomFace = 2;
inline constexpr std::int64_t kBackWall = 3;
inline constexpr std::int64_t kDischargeEdge = 4;
inline constexpr std::int64_t kFirstHoleFeature = 16;

/// What touches() leaves in its optional `hole` output where it did not look up the hole under the
/// centre (a deck without holes, a sphere out of reach, behind the back wall or past the discharge end).
inline constexpr std::int64_t kHoleNotLooked = INT64_MIN;

/// An infinite plane z = 0, solid below (the bench floor and the `sift contact` wall).
struct FlatDeck {
  /// Whether a sphere here can touch the deck at all (false: touches() finds nothing).
  bool within_reach(const Vec3& centre, double radius) const { return centre.z < radius; }
  int touches(const Vec3& centre, double radius, DeckTouch* out, std::int64_t* hole = nullptr) const {
    if (hole) *hole = kHoleNotLooked;
    const double overlap = radius - centre.z;
    if (overlap <= 0.0) return 0;
    out[0] = {{0.0, 0.0, 1.0}, overlap, kTopFace};
    return 1;
  }
  /// Flat plates have no holes.
  std::int64_t hole_at(double /*x*/, double /*y*/) const { return -1; }
};

}  // namespace sift::dem
