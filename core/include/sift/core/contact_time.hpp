#pragma once
// Time scales of a Hertzian contact, used to choose and to check the DEM time step.
#include "sift/core/material.hpp"

namespace sift::core {

/// Duration of an undamped Hertz impact: F = k xi^{3/2} with k = (2/3) Y~ sqrt(R_bar), reduced mass m*
/// and approach speed v. Closed form t_c = 2.9432 xi_max / v with xi_max = (5 m* v^2 / (4 k))^{2/5}
/// (Johnson, Contact Mechanics, 1985, sec. 11.4); 2.9432 = 0.8 B(2/5, 1/2).
double hertz_contact_time(double effective_modulus, double reduced_radius, double reduced_mass, double speed);

/// Peak force and peak overlap of the same impact (energy balance (1/2) m* v^2 = (2/5) k xi^{5/2}).
double hertz_peak_overlap(double effective_modulus, double reduced_radius, double reduced_mass, double speed);
double hertz_peak_force(double effective_modulus, double reduced_radius, double reduced_mass, double speed);
/// The inverse: the approach speed whose undamped impact peaks at `peak_overlap`.
double hertz_impact_speed(double effective_modulus, double reduced_radius, double reduced_mass,
                          double peak_overlap);

/// Rayleigh wave time of a sphere of radius r: pi r sqrt(rho/G) / (0.1631 sigma + 0.8766).
double rayleigh_time(const Material& material, double radius);

struct TimeStepLimits {
  /// The case default for a bed: min(t_c/12.5, 0.2 T_R), the largest step tried whose screening results
  /// (% passing, p per attempt, attempts per metre, residence time, transport speed) stay within the
  /// run-to-run spread of those at t_c/100, on the base case and a slot (docs/physics.md, "Time step").
  double recommended;
  /// A step that resolves one contact: min(t_c/50, 0.2 T_R). What a single sphere's trajectory needs (the
  /// passage probe follows one sphere's bounces, where a restitution error is not averaged out by a bed),
  /// and the step of the contact-law tests.
  double resolved;
  double stability;     // above this the explicit integration is not trusted: min(t_c/10, 0.5 T_R)
  double contact_time;  // t_c of the smallest sphere on another at the impact speed
  double rayleigh;      // T_R of the smallest sphere
};

/// Limits for the smallest sphere of the system, hitting an equal sphere at `impact_speed`.
TimeStepLimits time_step_limits(const Material& material, double smallest_diameter, double impact_speed);

}  // namespace sift::core
