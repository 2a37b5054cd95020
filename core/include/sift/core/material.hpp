#pragma once
// Material constants of the contact law (reference paper eqs. 3-4) and the surface properties of the
// deck. Particle-deck contacts use the particle's elastic constants (as the paper does, with the wall
// radius infinite) and the deck's own friction and damping.
#include <cmath>
#include <numbers>

namespace sift::core {

/// Friction and damping of a contact pair type (particle-particle or particle-deck).
struct SurfaceProperties {
  double sliding_friction = 0.3;    // mu_s, -
  double rolling_friction = 0.002;  // mu_r, - (torque mu_r R_i |F_n|)
  double damping_s = 0.0;           // gamma_n, s (normal damping time of eq. 3)

  bool operator==(const SurfaceProperties&) const = default;
};

struct Material {
  double density_kg_m3 = 2500.0;
  double young_pa = 1e7;      // Y
  double poisson = 0.29;      // sigma
  SurfaceProperties surface;  // particle-particle friction and damping

  bool operator==(const Material&) const = default;

  /// Y~ = Y / (1 - sigma^2), the modulus that appears in eq. 3.
  double effective_modulus() const { return young_pa / (1.0 - poisson * poisson); }
  double shear_modulus() const { return young_pa / (2.0 * (1.0 + poisson)); }
  /// (2 - sigma) / (2 (1 - sigma)): xi_s,max = mu_s * this * xi_n (eq. 4).
  double tangential_ratio() const { return (2.0 - poisson) / (2.0 * (1.0 - poisson)); }
  double sphere_mass(double diameter) const {
    return density_kg_m3 * std::numbers::pi / 6.0 * diameter * diameter * diameter;
  }
};

}  // namespace sift::core
