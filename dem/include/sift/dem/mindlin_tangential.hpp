#pragma once
// Tangential contact force of the reference paper, eq. 4 (Mindlin-Deresiewicz, Coulomb limited):
//   F_s = -mu_s |F_n| [1 - (1 - min(xi_s, xi_s,max) / xi_s,max)^{3/2}] xi_s_hat,
//   xi_s,max = mu_s (2 - sigma) / (2 (1 - sigma)) xi_n.
// xi_s is the contact's accumulated tangential displacement (its history). Each step it is projected onto
// the current tangent plane (DESIGN.md §3; the normal turns by a tiny angle per step, so the projection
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
inline Vec3 mindlin_tangential_force(const MindlinTangentialParams& p, TangentialHistory& h, const Vec3& n,
                                     const Vec3& tangential_velocity, double overlap, double normal_force,
                                     double dt) {
  Vec3 xi = h.xi;
  xi -= dot(xi, n) * n;  // onto the current tangent plane
  xi += tangential_velocity * dt;
  const double xi_max = p.sliding_friction * p.ratio * overlap;
  const double len = norm(xi);
  if (len == 0.0 || xi_max <= 0.0) {
    h.xi = (xi_max <= 0.0) ? Vec3{} : xi;
    return {};
  }
  const double inv_len = 1.0 / len;
  if (len >= xi_max) {  // sliding: xi is capped and the full Coulomb force acts
    h.xi = xi * (xi_max * inv_len);
    return xi * (-p.sliding_friction * normal_force * inv_len);
  }
  h.xi = xi;
  const double u = 1.0 - len / xi_max;              // in (0, 1]
  const double mobilised = 1.0 - u * std::sqrt(u);  // 1 - (1 - xi/xi_max)^{3/2}
  return xi * (-p.sliding_friction * normal_force * mobilised * inv_len);
}

}  // namespace sift::dem
