#pragma once
// Tangential contact force of the reference paper, eq. 4 (Mindlin-Deresiewicz, Coulomb limited):
//   F_s = -mu_s |F_n| [1 - (1 - min(xi_s, xi_s,max) / xi_s,max)^{3/2}] xi_s_hat,
//   xi_s,max = mu_s (2 - sigma) / (2 (1 - sigma)) xi_n.
// xi_s is the contact's accumulated tangential displacement (its history). Each step it is projected onto
// the current tangent plane (docs/physics.md; the normal turns by a tiny angle per step, so the projection
// shortens it only at second order), incremented by v_t dt and capped at xi_s,max, at which the force
// reaches mu_s |F_n|.
#include <cmath>

#include "sift/core/vec3.hpp"

namespace sift::dem {

using core::Vec3;

struct MindlinTangentialParams {
  double sliding_friction = 0;  // mu_s
  double ratio = 1;             // (2 - sigma) / (2 (1 - sigma))
};

/// The per-contact state of this law.
struct TangentialHistory {
  Vec3 xi;  // m
};

/// Updates the history for this step and returns the tangential force on sphere i.
/// Written without branches (selects only) so that the batch kernel runs it in SIMD lanes; the cases
/// are: sticking (|xi| < xi_max, partial mobilisation), sliding (|xi| >= xi_max: xi is capped and the full
/// Coulomb force acts; this includes mu_s = 0, where xi_max = 0 and the history is cleared), and
/// |xi| = 0 (no force).
inline Vec3 mindlin_tangential_force(const MindlinTangentialParams& p, TangentialHistory& h, const Vec3& n,
                                     const Vec3& tangential_velocity, double overlap, double normal_force,
                                     double dt) {
  Vec3 xi = h.xi;
  xi -= dot(xi, n) * n;  // onto the current tangent plane
  xi += tangential_velocity * dt;
  const double xi_max = p.sliding_friction * p.ratio * overlap;
  const double len = norm(xi);
  const double inv_len = 1.0 / (len > 0.0 ? len : 1.0);  // xi = 0 gives zero force either way
  const bool sliding = len >= xi_max;
  const double ratio = len / (xi_max > 0.0 ? xi_max : 1.0);
  const double u = sliding ? 0.0 : 1.0 - ratio;     // in [0, 1]
  const double mobilised = 1.0 - u * std::sqrt(u);  // 1 - (1 - xi/xi_max)^{3/2}
  h.xi = xi * (sliding ? xi_max * inv_len : 1.0);
  return xi * (-p.sliding_friction * normal_force * mobilised * inv_len);
}

}  // namespace sift::dem
