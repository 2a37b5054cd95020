// Verification of the contact law (reference paper eqs. 1-4) and the integrator against closed forms:
// Hertz impacts, restitution, and the oblique-impact benchmarks of Chung & Ooi (2011), tests 1-8.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sift/core/contact_time.hpp"
#include "sift/dem/impact.hpp"

namespace {

using sift::dem::ImpactSetup;
using sift::dem::simulate_impact;

// Chung & Ooi use real materials; the elastic constants below are of that kind (an aluminium-like
// sphere, 0.2 m across). The closed forms hold for any constants.
ImpactSetup setup(double speed, double angle_deg = 0.0, bool sphere = false) {
  ImpactSetup s;
  s.material.young_pa = 7.0e10;
  s.material.poisson = 0.33;
  s.material.density_kg_m3 = 2700;
  s.material.surface = {0.0, 0.0, 0.0};
  s.diameter = 0.2;
  s.speed = speed;
  s.angle_rad = angle_deg * std::numbers::pi / 180.0;
  s.against_sphere = sphere;
  return s;
}

// Test 1 (two equal spheres) and test 2 (sphere on a rigid plane): elastic normal impact. Closed forms
// of Hertz theory for duration, peak force and peak overlap. With dt = t_c/2000 the contact start and end
// are each resolved to one step (duration error <= 2 dt/t_c = 0.1 %); the peak values carry the O(dt^2)
// error of velocity Verlet (< 1e-5). Tolerance 0.2 %.
TEST(ChungOoi, Test1And2ElasticNormalImpactMatchesHertz) {
  for (bool sphere : {false, true}) {
    for (double v : {0.2, 1.0, 3.9}) {
      const auto s = setup(v, 0.0, sphere);
      const auto r = simulate_impact(s);
      const double R = 0.5 * s.diameter, m = s.material.sphere_mass(s.diameter);
      const double rbar = sphere ? 0.5 * R : R, mbar = sphere ? 0.5 * m : m;
      const double Ye = s.material.effective_modulus();
      EXPECT_NEAR(r.contact_duration_s / sift::core::hertz_contact_time(Ye, rbar, mbar, v), 1.0, 2e-3)
          << "sphere=" << sphere << " v=" << v;
      EXPECT_NEAR(r.peak_force_n / sift::core::hertz_peak_force(Ye, rbar, mbar, v), 1.0, 2e-3);
      EXPECT_NEAR(r.max_overlap_m / sift::core::hertz_peak_overlap(Ye, rbar, mbar, v), 1.0, 2e-3);
      EXPECT_NEAR(r.restitution_normal, 1.0, 1e-4);  // no damping: energy returned
    }
  }
}

// Test 3: restitution against gamma_n. Dimensional analysis of eq. 3 shows e depends on gamma_n only
// through gamma_n v / xi_max, i.e. on gamma_n v^{1/5}: scaling gamma_n by (v1/v2)^{1/5} when the speed
// goes from v1 to v2 must leave e unchanged (to discretisation error, 1e-3). For weak damping, the
// first-order energy loss over the undamped trajectory gives the closed form
//   1 - e^2 = 4 gamma_n K xi_max^{3/2} I / (m* v),  K = Y~ sqrt(R_bar),  I = (2/5) B(3/5, 3/2) = 0.50445,
// whose neglected second-order term is below 3 % of 1 - e at e = 0.99 (checked against the simulation).
TEST(ChungOoi, Test3RestitutionFollowsDampingLaw) {
  auto s = setup(1.0);
  double previous = 1.0;
  for (double gamma : {1e-6, 1e-5, 4e-5, 1.6e-4}) {
    s.material.surface.damping_s = gamma;
    const double e = simulate_impact(s).restitution_normal;
    EXPECT_LT(e, previous);  // monotonic in gamma_n
    previous = e;
    auto s2 = s;
    s2.speed = 0.1;
    s2.material.surface.damping_s = gamma * std::pow(1.0 / 0.1, 0.2);
    EXPECT_NEAR(simulate_impact(s2).restitution_normal, e, 1e-3) << gamma;
  }
  // First-order closed form for weak damping.
  const double R = 0.1, m = s.material.sphere_mass(0.2), v = 1.0;
  const double K = s.material.effective_modulus() * std::sqrt(R);
  const double xi_max = std::pow(15.0 * m * v * v / (8.0 * K), 0.4);
  const double gamma = 2e-6;
  s.material.surface.damping_s = gamma;
  const double e = simulate_impact(s).restitution_normal;
  const double one_minus_e2 = 4.0 * gamma * K * std::pow(xi_max, 1.5) * 0.50445 / (m * v);
  EXPECT_NEAR((1.0 - e * e) / one_minus_e2, 1.0, 0.03);
  // And the inverse problem: the damping found for a target restitution reproduces it.
  for (double target : {0.3, 0.5, 0.9}) {
    auto t = setup(1.0);
    t.material.surface.damping_s = sift::dem::damping_for_restitution(t, target);
    EXPECT_NEAR(simulate_impact(t).restitution_normal, target, 1e-4);
  }
}

// Tests 4 and 8: oblique impacts. In the gross-sliding regime (large incidence angle) the tangential
// impulse is mu_s times the normal impulse whatever the tangential law, so with J_n = m* (1 + e) v_n:
//   wall: dv_t = -mu (1 + e) v_n,  dw = (5/2) dv_t / R  (angular impulse R J_t = I dw).
// Two spheres in their centre-of-mass frame: each has v_n/2 and gets dv_t = -mu (1 + e) v_n / 2.
// Tolerances: on a wall 0.5 % of dv_t (the tangential force is below mu |F_n| only while xi_s grows to
// xi_s,max at the very start). Between two spheres the line of centres also turns during the contact, by
// theta ~ v_t t_c / (2R) ~ 5e-4 rad at 0.1 m/s, so the normal force gets a tangential share of relative
// size ~ theta / (2 mu) ~ 0.3 %: 1 % of dv_t.
TEST(ChungOoi, Test4And8ObliqueImpactInGrossSliding) {
  const double mu = 0.1;
  for (bool sphere : {false, true}) {
    for (double angle : {60.0, 75.0}) {
      auto s = setup(sphere ? 0.1 : 1.0, angle, sphere);
      s.material.surface.sliding_friction = mu;
      const auto r = simulate_impact(s);
      const double vn = s.speed * std::cos(s.angle_rad), vt = s.speed * std::sin(s.angle_rad);
      const double share = sphere ? 0.5 : 1.0;
      const double vt_in = share * vt;
      const double dv = -mu * (1.0 + r.restitution_normal) * share * vn;
      const double tol = (sphere ? 1e-2 : 5e-3) * std::abs(dv);
      EXPECT_NEAR(r.rebound_tangential_velocity_m_s, vt_in + dv, tol) << angle << sphere;
      // The contact is below the centre: torque (-R z) x (J_t y) = R J_t x, so I dw_x = m R dv_t and the
      // sphere starts rolling forwards (w_x < 0 for motion along +Y).
      EXPECT_NEAR(r.rebound_angular_velocity_rad_s, 2.5 * dv / 0.1, 2.5 * tol / 0.1);
    }
  }
}

// Test 4 at small angles (sticking regime) and the limits: whatever the regime, the angular impulse
// equals R times the tangential impulse (I dw = m R dv_t), to rounding; frictionless impacts keep their
// tangential velocity and get no spin; the rebound never exceeds the incoming energy.
TEST(ChungOoi, Test4ImpulseBalanceAtAllAngles) {
  for (double angle : {5.0, 20.0, 45.0, 70.0}) {
    auto s = setup(1.0, angle);
    s.material.surface.sliding_friction = 0.3;
    const auto r = simulate_impact(s);
    const double R = 0.1, vt = std::sin(s.angle_rad);
    const double dv = r.rebound_tangential_velocity_m_s - vt;
    EXPECT_NEAR(0.4 * R * r.rebound_angular_velocity_rad_s, dv, 1e-9 + 1e-6 * std::abs(dv)) << angle;
    const double ke_in = 1.0, ke_out = std::pow(r.rebound_tangential_velocity_m_s, 2) +
                                       std::pow(r.restitution_normal * std::cos(s.angle_rad), 2) +
                                       0.4 * R * R * std::pow(r.rebound_angular_velocity_rad_s, 2);
    EXPECT_LE(ke_out, ke_in * (1.0 + 1e-6));
    s.material.surface.sliding_friction = 0.0;
    const auto f = simulate_impact(s);
    EXPECT_NEAR(f.rebound_tangential_velocity_m_s, vt, 1e-12);
    EXPECT_NEAR(f.rebound_angular_velocity_rad_s, 0.0, 1e-12);
  }
}

// Tests 5 and 6: normal impact of a spinning sphere (constant normal speed, various spins, both senses).
// A fast spin slides through the whole contact: the centre gains |dv_t| = mu (1 + e) v_n in the direction
// the contact point is dragged, and the spin drops by (5/2) |dv_t| / R. A spin of w R = 10 v_n.
TEST(ChungOoi, Test5And6SpinningSphereNormalImpact) {
  const double mu = 0.2;
  for (double sense : {1.0, -1.0}) {
    auto s = setup(1.0);
    s.material.surface.sliding_friction = mu;
    s.spin = sense * 10.0 / 0.1;
    const auto r = simulate_impact(s);
    const double dv = mu * (1.0 + r.restitution_normal) * 1.0;
    // Spin +w_x with the contact point below the centre: the surface point moves along +Y (w x (-R z)),
    // so friction pushes the sphere along -Y and slows the spin.
    EXPECT_NEAR(r.rebound_tangential_velocity_m_s, -sense * dv, 5e-3 * dv);
    EXPECT_NEAR(r.rebound_angular_velocity_rad_s, s.spin - sense * 2.5 * dv / 0.1, 5e-3 * 2.5 * dv / 0.1);
  }
}

// Test 7: two identical spheres with spins, head-on. The spins (both +w_x) drag the two surfaces at the
// contact in opposite directions, so they slide: the normal rebound stays that of the spin-free impact and
// each sphere's spin changes by (5/2) dv_t / R. The centres drift sideways during contact, turning the
// normal slightly (as in test 8): 1 % of dv_t.
TEST(ChungOoi, Test7TwoSpinningSpheres) {
  auto s = setup(1.0, 0.0, true);
  s.material.surface.sliding_friction = 0.2;
  s.material.surface.damping_s = 1e-5;
  const double e0 = simulate_impact(s).restitution_normal;
  s.spin = 50.0;  // both spheres get +w_x: surfaces at the contact move in opposite directions
  const auto r = simulate_impact(s);
  EXPECT_NEAR(r.restitution_normal, e0, 1e-3);
  const double dv = r.rebound_tangential_velocity_m_s;
  EXPECT_NEAR(0.4 * 0.1 * (r.rebound_angular_velocity_rad_s - 50.0), dv, 1e-2 * std::abs(dv));
  EXPECT_GT(std::abs(dv), 0.0);
}

}  // namespace
