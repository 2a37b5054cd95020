// sift contact: one impact, simulated with the engine's contact code. Helps choose gamma_n and dt.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/impact.hpp"

namespace sift::app {
namespace {

struct ContactOptions {
  std::string against = "wall";
  double diameter_mm = 2.0, speed = 1.0, angle_deg = 0.0, spin = 0.0;
  double young = 1e7, poisson = 0.29, density = 2500, damping = 0.0, sliding = 0.3, rolling = 0.002;
  double target_restitution = -1.0;
  double time_step = 0.0;
  bool json = false;
};

void check(bool ok, const std::string& field, double value, const std::string& allowed) {
  if (!ok) throw core::InputError(field, std::to_string(value), allowed);
}

void run_contact(const ContactOptions& o) {
  check(o.diameter_mm > 0 && o.diameter_mm <= 1000, "--diameter-mm", o.diameter_mm, "(0, 1000]");
  check(o.speed > 0 && o.speed <= 100, "--speed-m-s", o.speed, "(0, 100]");
  check(o.angle_deg >= 0 && o.angle_deg < 90, "--angle-deg", o.angle_deg, "[0, 90)");
  check(o.young > 0 && o.young <= 1e13, "--young-pa", o.young, "(0, 1e13]");
  check(o.poisson >= 0 && o.poisson < 0.5, "--poisson", o.poisson, "[0, 0.5)");
  check(o.density > 0 && o.density <= 1e5, "--density-kg-m3", o.density, "(0, 1e5]");
  check(o.damping >= 0 && o.damping <= 1, "--damping-s", o.damping, "[0, 1]");
  check(o.sliding >= 0 && o.sliding <= 10, "--sliding-friction", o.sliding, "[0, 10]");
  check(o.rolling >= 0 && o.rolling <= 1, "--rolling-friction", o.rolling, "[0, 1]");
  check(o.time_step >= 0, "--time-step-s", o.time_step, "[0, inf) (0: automatic)");
  const bool wants_target = o.target_restitution >= 0;
  if (wants_target)
    check(o.target_restitution > 0 && o.target_restitution <= 1, "--target-restitution", o.target_restitution,
          "(0, 1]");

  dem::ImpactSetup s;
  s.material.young_pa = o.young;
  s.material.poisson = o.poisson;
  s.material.density_kg_m3 = o.density;
  s.material.surface = {o.sliding, o.rolling, o.damping};
  s.diameter = core::units::from_mm(o.diameter_mm);
  s.speed = o.speed;
  s.angle_rad = core::units::from_deg(o.angle_deg);
  s.spin = o.spin;
  s.against_sphere = o.against == "sphere";
  s.time_step = o.time_step;
  nlohmann::json j;
  if (wants_target) {
    s.material.surface.damping_s = dem::damping_for_restitution(s, o.target_restitution);
    j["damping_s"] = s.material.surface.damping_s;
    j["target_restitution"] = o.target_restitution;
  }
  const auto r = dem::simulate_impact(s);
  j["against"] = o.against;
  j["contact_duration_s"] = r.contact_duration_s;
  j["hertz_contact_duration_s"] = r.hertz_contact_duration_s;
  j["peak_force_n"] = r.peak_force_n;
  j["max_overlap_m"] = r.max_overlap_m;
  j["restitution_normal"] = r.restitution_normal;
  j["rebound_tangential_velocity_m_s"] = r.rebound_tangential_velocity_m_s;
  j["rebound_angular_velocity_rad_s"] = r.rebound_angular_velocity_rad_s;
  j["recommended_time_step_s"] = r.recommended_time_step_s;
  j["time_step_used_s"] = r.time_step_used_s;
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  if (wants_target)
    std::printf("damping_s (for e = %.4g): %.6g s\n", o.target_restitution, s.material.surface.damping_s);
  std::printf("impact on a %s: d = %.4g mm, v = %.4g m/s, angle = %.4g deg\n", o.against.c_str(),
              o.diameter_mm, o.speed, o.angle_deg);
  std::printf("  contact duration      %.6g s   (undamped Hertz: %.6g s)\n", r.contact_duration_s,
              r.hertz_contact_duration_s);
  std::printf("  peak normal force     %.6g N\n  max overlap           %.6g m\n", r.peak_force_n,
              r.max_overlap_m);
  std::printf("  normal restitution    %.6g\n", r.restitution_normal);
  std::printf("  rebound tangential v  %.6g m/s\n  rebound spin          %.6g rad/s\n",
              r.rebound_tangential_velocity_m_s, r.rebound_angular_velocity_rad_s);
  std::printf("  recommended dt        %.6g s\n", r.recommended_time_step_s);
}

}  // namespace

void add_contact_command(CLI::App& app) {
  auto o = std::make_shared<ContactOptions>();
  auto* c =
      app.add_subcommand("contact", "Simulate one impact: restitution, duration, peak force, time step");
  c->add_option("--against", o->against, "wall or sphere")->check(CLI::IsMember({"wall", "sphere"}));
  c->add_option("--diameter-mm", o->diameter_mm, "sphere diameter (mm)");
  c->add_option("--speed-m-s", o->speed, "approach speed (m/s)");
  c->add_option("--angle-deg", o->angle_deg, "incidence angle from the normal (deg, 0 = normal)");
  c->add_option("--spin-rad-s", o->spin, "initial angular velocity about X (rad/s)");
  c->add_option("--young-pa", o->young, "Young's modulus Y (Pa)");
  c->add_option("--poisson", o->poisson, "Poisson ratio");
  c->add_option("--density-kg-m3", o->density, "density (kg/m^3)");
  c->add_option("--damping-s", o->damping, "normal damping gamma_n (s)");
  c->add_option("--sliding-friction", o->sliding, "mu_s");
  c->add_option("--rolling-friction", o->rolling, "mu_r");
  c->add_option("--target-restitution", o->target_restitution,
                "find the gamma_n that gives this restitution");
  c->add_option("--time-step-s", o->time_step, "time step (s; default t_c/2000)");
  c->add_flag("--json", o->json, "print one JSON document");
  c->callback([o] { run_contact(*o); });
}

}  // namespace sift::app
