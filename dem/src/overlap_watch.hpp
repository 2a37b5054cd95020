#pragma once
// The deepest overlap beyond the blow-up limit that one thread's force pass met (private to the
// engine's passes): checked per contact with one comparison that is almost never true.
#include <cstdint>

#include "sift/dem/blow_up.hpp"

namespace sift::dem {

struct OverlapWatch {
  double fraction = 0;         // overlap / smaller radius of the deepest one seen (0: none beyond the limit)
  double overlap = 0;          // m
  std::uint32_t i = 0, j = 0;  // slots; j unused for the deck
  bool deck = false;

  void clear() { fraction = 0; }
  /// Keeps the contact if its overlap exceeds the limit and is the deepest so far.
  void check(double contact_overlap, double smaller_radius, std::uint32_t si, std::uint32_t sj,
             bool with_deck) {
    if (contact_overlap <= kBlowUpOverlapFraction * smaller_radius) return;
    const double f = contact_overlap / smaller_radius;
    if (f <= fraction) return;
    *this = {f, contact_overlap, si, sj, with_deck};
  }
};

}  // namespace sift::dem
