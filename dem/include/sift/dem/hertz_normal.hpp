#pragma once
// Normal contact force of the reference paper, eq. 3: Hertz elasticity with a damping term that scales
// with the contact stiffness,
//   F_n = Y~ sqrt(R_bar) sqrt(xi_n) [ (2/3) xi_n - gamma_n (v_ij . n) ],
// with Y~ = Y / (1 - sigma^2), R_bar = R_i R_j / (R_i + R_j) (R_i for a wall), gamma_n a time (s).
// v_ij . n < 0 while the spheres approach, so damping adds repulsion on approach and removes it on
// rebound. A negative (attractive) total is clipped to zero: contacts do not glue.
#include <algorithm>
#include <cmath>

namespace sift::dem {

struct HertzNormalParams {
  double effective_modulus = 0;  // Y~, Pa
  double damping_s = 0;          // gamma_n, s
};

/// Magnitude of the normal force (>= 0) for overlap xi_n > 0 and normal relative speed v_n = v_ij . n.
inline double hertz_normal_force(const HertzNormalParams& p, double sqrt_reduced_radius, double overlap,
                                 double normal_speed) {
  const double scale = p.effective_modulus * sqrt_reduced_radius * std::sqrt(overlap);
  return std::max(0.0, scale * ((2.0 / 3.0) * overlap - p.damping_s * normal_speed));
}

}  // namespace sift::dem
