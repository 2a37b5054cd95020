#pragma once
// Conveying by an inclined deck vibrating along a line (docs/models.md, "Operating conditions"): the motion
// of a point mass on the deck, which either sticks to the plate, slides on it with Coulomb friction, or is
// thrown off when the plate's downward acceleration exceeds gravity's normal component and flies until it
// lands (plastically along the normal, with a Coulomb impulse along the deck). The classical model of
// vibratory conveying (docs/references.md): it gives the transport speed along the deck and the impacts
// per metre from the stroke (A, f, beta) and the incline alpha, with one effective friction coefficient
// that stands for the bed's dissipation (the spheres of a bed roll and shear over each other, so a bed
// conveys like a point mass of lower friction than one sphere on the plate).
#include <span>
#include <vector>

#include "sift/core/screen_design.hpp"

namespace sift::process_models {

/// A omega^2 sin(beta) / (g cos(alpha)): > 1 when the deck throws a particle off in each cycle.
double normal_throw_number(const core::ScreenDesign& s);

struct ConveyingPath {
  std::vector<double> arrival_time_s;  // when the point mass reaches each requested distance (inf: never)
  double flight_fraction = 0;          // of the time it spends in the air (0 when never thrown off), over the
                                       // same last whole cycles as impacts_per_s
  /// Landings per second over the last whole cycles stepped (up to four, so that a flight longer than one
  /// cycle, beyond the normal throw number sqrt(1 + pi^2) = 3.30, lands at its own rate): f for a mass
  /// thrown once a cycle, 0 for one that never leaves the plate.
  double impacts_per_s = 0;
  /// The landings' mean approach angle to the deck normal in the flow plane, atan(|slip| / closing speed)
  /// relative to the plate, over the same cycles (0 when it never lands): a steeper deck or a longer flight
  /// lands more obliquely.
  double landing_angle_rad = 0;
  /// The landings' mean closing speed along the deck normal, relative to the plate (the normal speed the
  /// plastic landing takes away), over the same cycles (0 when it never lands): near 0 at a normal throw
  /// number just above 1, where the mass barely leaves the plate, and growing with the flight.
  double impact_speed_m_s = 0;
  /// The mass's mean slip speed on the plate (the distance it slides relative to the plate, either way,
  /// per second, its flights counting as no slip) over the same cycles: the bed's speed for a mass that
  /// slides down a still deck, near 0 for one that is thrown and sticks between landings. A particle on
  /// the plate crosses a new hole's column every pitch of slip (docs/models.md, "Operating conditions").
  double slip_speed_m_s = 0;
  /// The mean speed along the deck over the same cycles (slip_speed_m_s over it: the slip per metre
  /// conveyed, a constant of a periodic motion).
  double cycle_speed_m_s = 0;
};

/// The point mass released at rest on the deck at distance 0, conveyed until it has passed the last of
/// `distances` (m along the deck, ascending, >= 0), or `max_time_s` has passed, or it has stuck to the deck
/// for four whole cycles (the stalled bed of a slow corner: the rest are never reached). `friction` > 0 is
/// the effective coefficient.
ConveyingPath convey(const core::ScreenDesign& s, double friction, std::span<const double> distances,
                     double max_time_s = 30.0);

}  // namespace sift::process_models
