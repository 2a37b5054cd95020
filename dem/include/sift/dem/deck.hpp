#pragma once
// The decks a sphere can meet, as one closed set: the engine, its deck pass and every caller pick from
// this variant, so a new deck type is added here and nowhere else.
#include <cstdint>
#include <variant>

#include "sift/dem/deck_touch.hpp"
#include "sift/dem/perforated_deck.hpp"

namespace sift::dem {

/// No deck at all (free particles, pair tests).
struct NoDeck {
  int touches(const Vec3&, double, DeckTouch*) const { return 0; }
  std::int64_t hole_at(double, double) const { return -1; }
};

using Deck = std::variant<NoDeck, FlatDeck, PerforatedDeck>;

}  // namespace sift::dem
