#pragma once
// A simulation that has left the regime the contact law and the explicit integrator can represent: a
// non-finite position, velocity or spin, or an overlap beyond kBlowUpOverlapFraction of the smaller
// radius. The engine stops at the step where it sees one and throws BlowUp (exit 1); the screen
// simulation adds the diagnosis that needs the case (docs/physics.md, "Blow-ups").
#include <cstdint>
#include <string>

#include "sift/core/errors.hpp"

namespace sift::dem {

/// Overlaps beyond this fraction of the smaller radius stop the run. Hertz theory is a small-strain law;
/// the soft constants of the reference cases reach about 10 % of the radius at 1 m/s impacts and 30 %
/// only at about 4 m/s, several times the fastest impacts on a vibrating screen. A deeper overlap means
/// the step did not resolve the impact, or an impact far faster than the case declares.
inline constexpr double kBlowUpOverlapFraction = 0.3;

/// What the engine saw: the first non-finite sphere, or the deepest overlap beyond the limit.
struct BlowUpFacts {
  enum class Kind { kNonFinite, kOverlap } kind = Kind::kOverlap;
  double time_s = 0;
  std::int64_t step = 0;
  std::uint64_t id_i = 0;             // the sphere (its particle id)
  bool with_deck = false;             // the other body is the deck (id_j unused)
  std::uint64_t id_j = 0;             // the other sphere
  double radius_i = 0, radius_j = 0;  // m (radius_j: 0 for the deck)
  double mass_i = 0, mass_j = 0;      // kg
  double overlap = 0;                 // m
  double fraction() const;            // overlap / smaller radius
  std::string describe() const;       // one sentence: what happened, where, when
};

class BlowUp : public core::RuntimeFailure {
 public:
  explicit BlowUp(const BlowUpFacts& f) : core::RuntimeFailure(f.describe()), facts_(f) {}
  const BlowUpFacts& facts() const { return facts_; }

 private:
  BlowUpFacts facts_;
};

}  // namespace sift::dem
