#pragma once
// Rolling resistance of the reference paper, eq. 2: a torque -mu_r R_i |F_n| omega_hat_i on sphere i per
// contact. Every such torque on a sphere points along -omega_hat_i, so a contact only adds the scalar
// mu_r R_i |F_n| to the sphere's rolling moment; the integrator applies the sum along -omega_hat and
// caps the change of spin so that friction can stop a rotation but never reverse it within a step.
#include <algorithm>
#include <cmath>

#include "sift/core/vec3.hpp"

namespace sift::dem {

using core::Vec3;

struct RollingFrictionParams {
  double rolling_friction = 0;  // mu_r
};

/// mu_r |F_n|: the rolling moment of one contact on a sphere of radius R is R times this.
inline double rolling_moment_per_radius(const RollingFrictionParams& p, double normal_force) {
  return p.rolling_friction * normal_force;
}

/// The spin w of a sphere with inverse inertia inv_i after a rolling moment M (N m) over a time h.
/// Without branches: whether a sphere has contacts (M > 0) changes from sphere to sphere at random, and
/// a mispredicted branch costs more than the square root and the division it would spare; the division
/// is made whatever the spin (by 1 without one) and the value selected. By value, so that a loop over
/// spheres keeps its locals in SIMD registers.
inline Vec3 rolled_spin(Vec3 w, double moment, double inv_inertia, double h) {
  const double spin = norm(w);
  const double drop = std::min(moment * inv_inertia * h, spin);
  const bool spinning = spin > 0.0;
  const double ratio = (spin - drop) / (spinning ? spin : 1.0);
  return w * (spinning ? ratio : 1.0);
}

}  // namespace sift::dem
