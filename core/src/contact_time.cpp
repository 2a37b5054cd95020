#include "sift/core/contact_time.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sift::core {
namespace {
double stiffness(double effective_modulus, double reduced_radius) {
  return 2.0 / 3.0 * effective_modulus * std::sqrt(reduced_radius);
}
}  // namespace

double hertz_contact_time(double effective_modulus, double reduced_radius, double reduced_mass,
                          double speed) {
  // t_c = 2 int_0^{xi_max} dxi / sqrt(v^2 - (4k/5m*) xi^{5/2}) = 2 (xi_max/v) int_0^1 du / sqrt(1 - u^{5/2}).
  return 2.9432 * hertz_peak_overlap(effective_modulus, reduced_radius, reduced_mass, speed) / speed;
}

double hertz_peak_overlap(double effective_modulus, double reduced_radius, double reduced_mass,
                          double speed) {
  const double k = stiffness(effective_modulus, reduced_radius);
  return std::pow(5.0 * reduced_mass * speed * speed / (4.0 * k), 0.4);
}

double hertz_peak_force(double effective_modulus, double reduced_radius, double reduced_mass, double speed) {
  const double k = stiffness(effective_modulus, reduced_radius);
  return k * std::pow(hertz_peak_overlap(effective_modulus, reduced_radius, reduced_mass, speed), 1.5);
}

double hertz_impact_speed(double effective_modulus, double reduced_radius, double reduced_mass,
                          double peak_overlap) {
  const double k = stiffness(effective_modulus, reduced_radius);
  return std::sqrt(4.0 * k * std::pow(peak_overlap, 2.5) / (5.0 * reduced_mass));
}

double rayleigh_time(const Material& material, double radius) {
  return std::numbers::pi * radius * std::sqrt(material.density_kg_m3 / material.shear_modulus()) /
         (0.1631 * material.poisson + 0.8766);
}

TimeStepLimits time_step_limits(const Material& material, double smallest_diameter, double impact_speed) {
  const double r = 0.5 * smallest_diameter;
  const double m = material.sphere_mass(smallest_diameter);
  TimeStepLimits l{};
  l.contact_time =
      hertz_contact_time(material.effective_modulus(), 0.5 * r, 0.5 * m, std::max(impact_speed, 1e-3));
  l.rayleigh = rayleigh_time(material, r);
  // docs/physics.md, "Time step": 12.5 steps per contact of the finest pair keep a bed's screening
  // statistics within their run-to-run spread; 50 resolve one contact's restitution to 2 %.
  l.recommended = std::min(l.contact_time / 12.5, 0.2 * l.rayleigh);
  l.resolved = std::min(l.contact_time / 50.0, 0.2 * l.rayleigh);
  l.stability = std::min(l.contact_time / 10.0, 0.5 * l.rayleigh);
  return l;
}

}  // namespace sift::core
