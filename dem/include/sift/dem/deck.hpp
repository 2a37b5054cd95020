#pragma once
// The decks a sphere can meet, as one closed set: the engine, its deck pass and every caller pick from
// this variant, so a new deck type is added here and nowhere else.
#include <cmath>
#include <cstdint>
#include <variant>

#include "sift/core/units.hpp"
#include "sift/dem/deck_touch.hpp"
#include "sift/dem/perforated_deck.hpp"

namespace sift::dem {

/// No deck at all (free particles, pair tests).
struct NoDeck {
  bool within_reach(const Vec3&, double) const { return false; }
  int touches(const Vec3&, double, DeckTouch*, std::int64_t* hole = nullptr) const {
    if (hole) *hole = kHoleNotLooked;
    return 0;
  }
  std::int64_t hole_at(double, double) const { return -1; }
};

using Deck = std::variant<NoDeck, FlatDeck, PerforatedDeck>;

/// Gravity in the deck frame (X across, Y down the incline along the flow, Z normal to the deck) of a deck
/// inclined by `incline_rad`: the deck descends along +Y. The one definition of the screen simulation and
/// the passage probe.
inline Vec3 deck_frame_gravity(double incline_rad) {
  const double g = core::units::kGravity;
  return {0.0, g * std::sin(incline_rad), -g * std::cos(incline_rad)};
}

}  // namespace sift::dem
