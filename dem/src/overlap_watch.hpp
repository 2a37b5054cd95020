#pragma once
// The deepest overlap beyond the blow-up limit that one thread's force pass met (private to the
// engine's passes): checked per contact with one comparison that is almost never true.
#include <cstdint>

#include "sift/dem/blow_up.hpp"

namespace sift::dem {

struct OverlapWatch {
  double excess = 0;  // overlap / limit of the worst one seen (0: none beyond its limit)
  double overlap = 0, limit = 0, loading_mass = 0;  // m, m, kg
  std::uint32_t i = 0, j = 0;                       // slots; j unused for the deck
  bool deck = false;
  // Set by the engine before a pass: what the limits are computed from.
  double modulus = 0;         // Pa, the law's effective modulus
  double declared_speed = 0;  // m/s (0: the fixed kBlowUpOverlapFraction)

  void clear() { excess = 0; }
  /// Beyond the smallest limit there is: the one comparison every contact makes, almost never true.
  static bool suspect(double contact_overlap, double smaller_radius) {
    return contact_overlap > kBlowUpOverlapFraction * smaller_radius;
  }
  /// Keeps a suspect contact if its overlap exceeds its own limit (blow_up.hpp) by more than any other so
  /// far.
  void check(double contact_overlap, double smaller_radius, double reduced_radius, double loading_inv_mass,
             std::uint32_t si, std::uint32_t sj, bool with_deck) {
    const double m = 1.0 / loading_inv_mass;
    const double lim = blow_up_overlap_limit(modulus, reduced_radius, m, declared_speed, smaller_radius);
    if (contact_overlap <= lim) return;
    const double e = contact_overlap / lim;
    if (e <= excess) return;
    excess = e;
    overlap = contact_overlap;
    limit = lim;
    loading_mass = m;
    i = si;
    j = sj;
    deck = with_deck;
  }
};

}  // namespace sift::dem
