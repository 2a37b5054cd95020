#pragma once
// The load that contacts put on one sphere during one step: what the force pass adds up and the
// integrator applies (gravity is added by the integrator, not here).
#include "sift/core/vec3.hpp"

namespace sift::dem {

using core::Vec3;

/// Kept together, one cache line, because the pair loop adds all of it at once to two scattered spheres.
struct alignas(64) Load {
  Vec3 force;          // N
  Vec3 torque;         // N m
  double rolling = 0;  // sum of mu_r R |F_n| over the contacts, N m (applied along -omega_hat)

  void clear() { *this = Load{}; }
  Load& operator+=(const Load& o) {
    force += o.force;
    torque += o.torque;
    rolling += o.rolling;
    return *this;
  }
};

}  // namespace sift::dem
