#pragma once
// A simulation that has left the regime the contact law and the explicit integrator can represent: a
// non-finite position, velocity or spin, or an overlap beyond kBlowUpOverlapFraction of the smaller
// radius. The engine stops at the step where it sees one and throws BlowUp (exit 1); the screen
// simulation adds the diagnosis that needs the case (docs/physics.md, "Blow-ups").
#include <cstdint>
#include <string>

#include "sift/core/errors.hpp"

namespace sift::dem {

/// Overlaps beyond this fraction of the smaller radius stop the run, unless an impact the case declares
/// can reach deeper (blow_up_overlap_limit). Hertz theory is a small-strain law; the soft constants of
/// the reference cases reach about 10 % of the radius when two equal spheres meet at 1 m/s and 30 % only
/// at about 4 m/s, several times the fastest impacts on a vibrating screen. A deeper overlap means the
/// step did not resolve the impact, or an impact far faster than the case declares.
inline constexpr double kBlowUpOverlapFraction = 0.3;
/// No contact may overlap beyond this fraction of its smaller radius, whatever the case declares: the
/// centre of the smaller sphere would be close to the surface of the other body.
inline constexpr double kBlowUpOverlapCeiling = 0.9;

/// The overlap (m) at which a contact stops the run: 1.5 times the peak of an undamped Hertz impact at
/// the declared speed of a body of `loading_mass` on the contact (reduced radius `reduced_radius`), but
/// at least kBlowUpOverlapFraction and at most kBlowUpOverlapCeiling of `smaller_radius`
/// (docs/physics.md, "Blow-ups"). The loading mass is the heavier sphere of a pair and the heaviest
/// sphere of the bed for a deck contact: a 1 mm sphere lying on the deck, struck by a 5 mm sphere at
/// 0.3 m/s, is squeezed like a sphere of 125 times its mass hitting the deck, 30 % of its radius deep
/// with the reference constants; with declared_speed <= 0 the limit is the fixed fraction.
double blow_up_overlap_limit(double effective_modulus, double reduced_radius, double loading_mass,
                             double declared_speed, double smaller_radius);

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
  double limit = 0;                   // m, the contact's blow_up_overlap_limit
  double loading_mass = 0;            // kg, the mass the limit was set for
  double smaller_radius() const;      // m: the smaller sphere's, or the sphere's against the deck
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
