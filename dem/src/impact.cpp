#include "sift/dem/impact.hpp"

#include <algorithm>
#include <cmath>

#include "sift/core/contact_time.hpp"
#include "sift/core/errors.hpp"
#include "sift/dem/engine.hpp"

namespace sift::dem {

ImpactResult simulate_impact(const ImpactSetup& s) {
  const auto& m = s.material;
  const double r = 0.5 * s.diameter;
  const double mass = m.sphere_mass(s.diameter);
  const double reduced_radius = s.against_sphere ? 0.5 * r : r;
  const double reduced_mass = s.against_sphere ? 0.5 * mass : mass;
  ImpactResult out;
  out.hertz_contact_duration_s =
      core::hertz_contact_time(m.effective_modulus(), reduced_radius, reduced_mass, s.speed);
  out.recommended_time_step_s = core::time_step_limits(m, s.diameter, s.speed).recommended;
  const double dt = s.time_step > 0 ? s.time_step : out.hertz_contact_duration_s / 2000.0;
  out.time_step_used_s = dt;

  EngineConfig cfg;
  cfg.pair_law = ContactLaw::between(m, m.surface);
  cfg.deck_law = cfg.pair_law;
  cfg.gravity = {};
  cfg.time_step = dt;
  cfg.skin = 0.1 * r;
  cfg.threads = 1;
  Engine engine(cfg, s.against_sphere ? Deck{NoDeck{}} : Deck{FlatDeck{}});

  const double vn = s.speed * std::cos(s.angle_rad), vt = s.speed * std::sin(s.angle_rad);
  const double gap = 1e-3 * r;
  if (s.against_sphere) {
    // Striker above, moving down and along +Y; target below, the mirror image (CoM frame). The incidence
    // angle is taken against the line of centres at mid-contact: the spheres start offset backwards by the
    // tangential drift over the gap and half the (Hertz) contact time, so that the normal turns
    // symmetrically about Z during the contact.
    const double drift = 0.5 * vt * (2.0 * gap / vn + 0.5 * out.hertz_contact_duration_s);
    engine.add({{0, -drift, r + gap}, {0, 0.5 * vt, -0.5 * vn}, {s.spin, 0, 0}, r, m.density_kg_m3, 0, 0});
    engine.add({{0, drift, -r - gap}, {0, -0.5 * vt, 0.5 * vn}, {s.spin, 0, 0}, r, m.density_kg_m3, 1, 0});
  } else {
    engine.add({{0, 0, r + gap}, {0, vt, -vn}, {s.spin, 0, 0}, r, m.density_kg_m3, 0, 0});
  }
  const double approach = s.against_sphere ? vn : vn;  // normal approach speed (relative)
  bool started = false;
  std::int64_t contact_steps = 0;
  const std::int64_t limit = static_cast<std::int64_t>(50.0 * out.hertz_contact_duration_s / dt) + 100000;
  for (std::int64_t k = 0; k < limit; ++k) {
    engine.step();
    const auto& p = engine.particles();
    const bool touching =
        s.against_sphere ? engine.counts().pair_contacts > 0 : engine.counts().deck_contacts > 0;
    if (touching) {
      started = true;
      ++contact_steps;
      const Vec3 d = s.against_sphere ? p.x[0] - p.x[1] : Vec3{0, 0, p.x[0].z};
      const double dist = norm(d);
      out.max_overlap_m = std::max(out.max_overlap_m, (s.against_sphere ? 2 * r : r) - dist);
      // The normal force is the load's component along the line of centres (tangential is normal to it).
      out.peak_force_n = std::max(out.peak_force_n, dot(p.load[0].force, d) / dist);
    } else if (started) {
      break;
    }
  }
  if (!started) throw core::RuntimeFailure("the sphere never reached the contact partner");
  engine.synchronize();
  const auto& p = engine.particles();
  out.contact_duration_s = static_cast<double>(contact_steps) * dt;
  const double rebound_n = s.against_sphere ? (p.v[0].z - p.v[1].z) : p.v[0].z;  // along Z, as the approach
  out.restitution_normal = rebound_n / approach;
  out.rebound_tangential_velocity_m_s = p.v[0].y;
  out.rebound_angular_velocity_rad_s = p.w[0].x;
  return out;
}

double damping_for_restitution(ImpactSetup setup, double target) {
  if (!(target > 0.0 && target <= 1.0))
    throw core::InputError("target_restitution", std::to_string(target), "(0, 1]");
  setup.angle_rad = 0.0;
  setup.material.surface.sliding_friction = 0.0;
  auto restitution = [&](double gamma) {
    setup.material.surface.damping_s = gamma;
    return simulate_impact(setup).restitution_normal;
  };
  if (target >= restitution(0.0)) return 0.0;
  double lo = 0.0, hi = simulate_impact(setup).hertz_contact_duration_s * 0.01;
  while (restitution(hi) > target) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1.0) throw core::RuntimeFailure("no damping reaches the target restitution");
  }
  for (int it = 0; it < 50 && hi - lo > 1e-6 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (restitution(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace sift::dem
