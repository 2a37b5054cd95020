#pragma once
// A contact law composed of a normal, a tangential and a rolling sub-law (one parameter struct each),
// and the one stateless kernel that resolves a contact with it. Pair contacts and deck contacts call the
// same kernel: a deck is a body of infinite radius (R_bar = R_i) that does not spin.
#include "sift/core/material.hpp"
#include "sift/dem/hertz_normal.hpp"
#include "sift/dem/load.hpp"
#include "sift/dem/mindlin_tangential.hpp"
#include "sift/dem/rolling_friction.hpp"

namespace sift::dem {

struct ContactLaw {
  HertzNormalParams normal;
  MindlinTangentialParams tangential;
  RollingFrictionParams rolling;

  /// The law between two particles of `m`, or between a particle of `m` and a surface `s` (the deck):
  /// the elastic constants are the particle's in both cases, as in the reference paper.
  static ContactLaw between(const core::Material& m, const core::SurfaceProperties& s) {
    return {{m.effective_modulus(), s.damping_s},
            {s.sliding_friction, m.tangential_ratio()},
            {s.rolling_friction}};
  }
};

/// What one contact exerts, resolved once for both of its bodies.
struct ContactResult {
  Vec3 force;                 // total force on i: normal + tangential (j, if any, gets -force)
  Vec3 torque_dir;            // F_s x n: the torque on a body of radius R at the contact is R * torque_dir
  double rolling_per_radius;  // mu_r |F_n|: the rolling moment on a body of radius R is R * this (eq. 2)

  /// The load on the body of radius `radius` on `side` +1 (sphere i) or -1 (sphere j) of the contact.
  /// Both bodies feel the same torque and rolling moment per unit radius: the lever arm and the force
  /// both change sign from one to the other. Pair and deck contacts add their loads only through this.
  Load load_on(double side, double radius) const {
    Load l;
    l.force = side * force;
    l.torque = radius * torque_dir;
    l.rolling = radius * rolling_per_radius;
    return l;
  }
};

/// n: unit normal pointing from j (or the wall) towards i; overlap xi_n > 0; sqrt_reduced_radius:
/// sqrt(R_bar); relative_velocity: velocity of i's surface point relative to j's (or the wall's) at the
/// contact.
inline ContactResult resolve_contact(const ContactLaw& law, TangentialHistory& history, const Vec3& n,
                                     double overlap, double sqrt_reduced_radius,
                                     const Vec3& relative_velocity, double dt) {
  const double vn = dot(relative_velocity, n);
  const double fn = hertz_normal_force(law.normal, sqrt_reduced_radius, overlap, vn);
  const Vec3 vt = relative_velocity - vn * n;
  const Vec3 fs = mindlin_tangential_force(law.tangential, history, n, vt, overlap, fn, dt);
  return {fn * n + fs, cross(fs, n), rolling_moment_per_radius(law.rolling, fn)};
}

/// Velocity of sphere i's surface at the contact relative to sphere j's: v_i - v_j - (R_i w_i + R_j w_j) x n.
inline Vec3 contact_velocity(const Vec3& vi, const Vec3& wi, double ri, const Vec3& vj, const Vec3& wj,
                             double rj, const Vec3& n) {
  return vi - vj - cross(ri * wi + rj * wj, n);
}

}  // namespace sift::dem
