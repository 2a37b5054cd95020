#pragma once
// One impact of a sphere on the deck plane or on an equal sphere, simulated by the engine's own contact
// code: what `sift contact` reports, what users choose material constants and time steps with, and what
// the contact-law verification tests measure.
#include "sift/core/material.hpp"

namespace sift::dem {

struct ImpactSetup {
  core::Material material;      // elastic constants; material.surface holds mu_s, mu_r, gamma_n
  double diameter = 2e-3;       // m
  double speed = 1.0;           // approach speed, m/s (relative speed for two spheres)
  double angle_rad = 0.0;       // incidence angle from the normal (0 = normal impact)
  double spin = 0.0;            // initial angular velocity about X of the striking sphere, rad/s
  bool against_sphere = false;  // false: a fixed plane; true: an equal free sphere
  double time_step = 0.0;       // s; 0: t_c / 2000 from the Hertz closed form
};

struct ImpactResult {
  double contact_duration_s = 0;
  double peak_force_n = 0;  // peak normal force
  double max_overlap_m = 0;
  double restitution_normal = 0;               // -(rebound normal speed) / (approach normal speed)
  double rebound_tangential_velocity_m_s = 0;  // striking sphere's centre, along the incidence direction
  double rebound_angular_velocity_rad_s =
      0;                               // striking sphere, about X (negative: rolling forwards along +Y)
  double recommended_time_step_s = 0;  // TimeStepLimits::recommended at this speed and size
  double time_step_used_s = 0;
  double hertz_contact_duration_s = 0;  // undamped closed form for comparison
};

/// Two spheres: each moves at half the speed towards the other (centre-of-mass frame); the values
/// reported are the striking sphere's in that frame.
ImpactResult simulate_impact(const ImpactSetup& setup);

/// The gamma_n (s) that gives restitution `target` in (0, 1] for this impact (bisection on the simulated
/// impact: the restitution of eq. 3 falls monotonically with gamma_n).
double damping_for_restitution(ImpactSetup setup, double target);

}  // namespace sift::dem
