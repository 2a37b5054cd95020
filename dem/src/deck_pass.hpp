#pragma once
// The deck half of the engine's force evaluation (private to the engine): one thread's share of the
// particle-deck contacts, resolved in the deck's own moving frame by the same SIMD contact kernel as the
// pairs. docs/architecture.md, "The step loop".
#include <cstdint>
#include <vector>

#include "contact_batch.hpp"
#include "overlap_watch.hpp"
#include "sift/dem/particles.hpp"

namespace sift::dem {

/// One thread's working memory for the deck pass.
struct DeckScratch {
  std::uint32_t sphere[ContactBatch::kCapacity];        // per lane: the sphere
  TangentialHistory* history[ContactBatch::kCapacity];  // and its history slot (null: no slot left)
  ContactBatch batch;
  OverlapWatch deepest;             // of this pass, beyond the blow-up limit
  std::vector<std::uint32_t> near;  // the slots the deck can reach or that hold a deck history
};

/// The deck contacts of the live spheres in slots [lo, hi): every touching deck feature keeps its own
/// tangential history (DeckHistory). D is one of the deck types of engine.hpp (explicitly instantiated
/// in deck_pass.cpp).
template <class D>
struct DeckPass {
  Particles& particles;
  const std::uint8_t* dead;
  const D& deck;
  Vec3 deck_shift;     // m, where the deck frame's origin is now
  Vec3 deck_velocity;  // m/s
  const ContactLaw& law;
  double dt;
  double heaviest_inv_mass;  // 1 / the heaviest sphere's mass: what can load a sphere on the deck
  std::int64_t* holes;       // per slot: the hole touches() looked up (Engine::deck_hole), or null

  /// Returns the number of touching (sphere, feature) couples.
  std::int64_t run(DeckScratch& s, std::size_t lo, std::size_t hi) const;

 private:
  void flush(DeckScratch& s) const;
};

}  // namespace sift::dem
