#pragma once
// Contacts resolved together, one per SIMD lane. The step loop's cost is dominated by the contact
// kernel's chain of square roots and divisions (four and three per contact); run one contact at a time
// that chain is latency bound, while the same arithmetic over a batch of contacts laid out as a
// structure of arrays fills 4-8 vector lanes. The kernel is resolve_contact itself, the same law for
// pair and deck contacts; a batch holds contacts of one law. Private to the engine's force passes (and
// the micro-benchmarks).
#include <cstdint>

#include "sift/dem/contact_law.hpp"

namespace sift::dem {

struct ContactBatch {
  static constexpr int kCapacity = 64;
  int size = 0;
  bool full() const { return size == kCapacity; }

  // Inputs, as resolve_contact takes them.
  alignas(64) double nx[kCapacity], ny[kCapacity], nz[kCapacity];  // unit normal towards sphere i
  alignas(64) double overlap[kCapacity];                           // m
  alignas(64) double sqrt_rbar[kCapacity];                         // sqrt(m)
  alignas(64) double vx[kCapacity], vy[kCapacity], vz[kCapacity];  // contact point relative velocity
  // Tangential history: read before, written back by resolve().
  alignas(64) double hx[kCapacity], hy[kCapacity], hz[kCapacity];
  // Results.
  alignas(64) double fx[kCapacity], fy[kCapacity], fz[kCapacity];  // force on i
  alignas(64) double tx[kCapacity], ty[kCapacity], tz[kCapacity];  // F_s x n
  alignas(64) double rr[kCapacity];                                // mu_r |F_n|

  void set_history(int c, const Vec3& xi) {
    hx[c] = xi.x;
    hy[c] = xi.y;
    hz[c] = xi.z;
  }
  Vec3 history(int c) const { return {hx[c], hy[c], hz[c]}; }
  /// Lane c's result, as resolve_contact returned it.
  ContactResult result(int c) const { return {{fx[c], fy[c], fz[c]}, {tx[c], ty[c], tz[c]}, rr[c]}; }

  /// Resolves the `size` contacts with `law` (lane by lane exactly what resolve_contact computes).
  void resolve(const ContactLaw& law, double dt) {
    const int count = size;
#pragma omp simd
    for (int c = 0; c < count; ++c) {
      TangentialHistory h{{hx[c], hy[c], hz[c]}};
      const ContactResult r =
          resolve_contact(law, h, {nx[c], ny[c], nz[c]}, overlap[c], sqrt_rbar[c], {vx[c], vy[c], vz[c]}, dt);
      hx[c] = h.xi.x;
      hy[c] = h.xi.y;
      hz[c] = h.xi.z;
      fx[c] = r.force.x;
      fy[c] = r.force.y;
      fz[c] = r.force.z;
      tx[c] = r.torque_dir.x;
      ty[c] = r.torque_dir.y;
      tz[c] = r.torque_dir.z;
      rr[c] = r.rolling_per_radius;
    }
  }
};

}  // namespace sift::dem
