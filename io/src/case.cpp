#include "sift/io/case.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "sift/core/contact_time.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "toml_reader.hpp"

namespace sift::core {
namespace {
using detail::fmt_num;
using detail::TableReader;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A length read in mm, in m. A value > 0 in mm can still be 0 or subnormal in m (5e-324 mm): refused here,
// naming the field, rather than turning into a zero pitch, sphere mass or time step later (docs/testing.md,
// "Fuzzing").
double positive_length_m(double mm, const std::string& field) {
  const double m = units::from_mm(mm);
  if (!(m >= std::numeric_limits<double>::min()))
    throw InputError(field, fmt_num(mm),
                     "a length of at least " + fmt_num(units::to_mm(std::numeric_limits<double>::min())) +
                         " mm (a normal double in m)");
  return m;
}

const toml::table* section(const toml::table& root, const std::string& name, bool required) {
  const auto* node = root.get(name);
  if (!node) {
    if (required) throw InputError("[" + name + "]", "(missing)", "a table");
    return nullptr;
  }
  const auto* t = node->as_table();
  if (!t) throw InputError(name, "(not a table)", "a table [" + name + "]");
  return t;
}

void read_deck(const toml::table& root, Case& c) {
  TableReader r(section(root, "deck", true), "deck");
  auto& d = c.design;
  d.name = r.string("name").value_or("");
  d.aperture_x = positive_length_m(*r.number("aperture_x_mm", 0, 1000, true, true), "deck.aperture_x_mm");
  d.aperture_y = positive_length_m(*r.number("aperture_y_mm", 0, 1000, true, true), "deck.aperture_y_mm");
  d.bar_x = positive_length_m(*r.number("bar_x_mm", 0, 1000, true, true), "deck.bar_x_mm");
  d.bar_y = positive_length_m(*r.number("bar_y_mm", 0, 1000, true, true), "deck.bar_y_mm");
  d.length = positive_length_m(*r.number("length_mm", 0, 1e5, true, true), "deck.length_mm");
  d.thickness = positive_length_m(*r.number("thickness_mm", 0, 100, true, true), "deck.thickness_mm");
  d.incline_rad = units::from_deg(*r.number("incline_deg", -45, 45, true));
  const double width_mm = *r.number("width_mm", 0, 1e5, true, true);
  d.width = positive_length_m(width_mm, "deck.width_mm");
  // X is periodic: the width must hold a whole number of pitches, or the hole lattice would not close.
  const double n = d.width / d.pitch_x();
  const double nearest = std::max(1.0, std::round(n));
  if (std::abs(n - nearest) > 1e-6 * nearest) {
    throw InputError(
        "deck.width_mm", fmt_num(width_mm),
        "a whole multiple of the pitch aperture_x_mm + bar_x_mm = " + fmt_num(units::to_mm(d.pitch_x())) +
            " mm (nearest: " + fmt_num(units::to_mm(nearest * d.pitch_x())) + " mm)");
  }
  r.reject_unknown();
}

void read_vibration(const toml::table& root, Case& c) {
  TableReader r(section(root, "vibration", true), "vibration");
  auto& d = c.design;
  d.amplitude = units::from_mm(*r.number("amplitude_mm", 0, 100, true));
  d.frequency_hz = *r.number("frequency_hz", 0, 1000, true);
  d.vibration_angle_rad = units::from_deg(*r.number("angle_deg", 0, 180, true));
  r.reject_unknown();
}

SurfaceProperties read_surface(TableReader& r) {
  SurfaceProperties s;
  s.sliding_friction = *r.number("sliding_friction", 0, 10, true);
  s.rolling_friction = *r.number("rolling_friction", 0, 1, true);
  s.damping_s = *r.number("damping_s", 0, 1, true);
  return s;
}

void read_material(const toml::table& root, Case& c) {
  TableReader r(section(root, "material", true), "material");
  auto& m = c.material;
  m.density_kg_m3 = *r.number("density_kg_m3", 0, 1e5, true, true);
  m.young_pa = *r.number("young_pa", 0, 1e13, true, true);
  m.poisson = *r.number("poisson", 0, 0.5, true, false, true);
  m.surface = read_surface(r);
  r.reject_unknown();
  TableReader w(section(root, "deck_contact", true), "deck_contact");
  c.deck_surface = read_surface(w);
  w.reject_unknown();
}

void read_feed(const toml::table& root, Case& c) {
  TableReader r(section(root, "feed", true), "feed");
  auto& f = c.feed;
  f.mass_rate_kg_s = *r.number("rate_kg_s", 0, 1e3, true);
  const auto d = r.numbers("diameters_mm", 0, 1000, true);
  const auto w = r.numbers("mass_fractions", 0, 1, false);
  if (w.size() != d.size()) {
    throw InputError("feed.mass_fractions", "(" + std::to_string(w.size()) + " values)",
                     "one per diameter (" + std::to_string(d.size()) + ")");
  }
  double sum = 0;
  for (double x : w) sum += x;
  if (std::abs(sum - 1.0) > 1e-6)
    throw InputError("feed.mass_fractions", "(sum " + fmt_num(sum) + ")", "a sum of 1");
  f.classes.clear();
  for (size_t k = 0; k < d.size(); ++k) {
    if (k > 0 && d[k] <= d[k - 1])
      throw InputError("feed.diameters_mm[" + std::to_string(k) + "]", fmt_num(d[k]),
                       "increasing diameters (greater than " + fmt_num(d[k - 1]) + ")");
    const std::string field = "feed.diameters_mm[" + std::to_string(k) + "]";
    const double d_m = positive_length_m(d[k], field);
    // Increasing in mm can still be equal in m (two values a rounding apart).
    if (k > 0 && !(d_m > f.classes.back().diameter))
      throw InputError(field, fmt_num(d[k]), "increasing diameters (greater than " + fmt_num(d[k - 1]) + ")");
    f.classes.push_back({d_m, w[k]});
  }
  f.zone_start =
      units::from_mm(r.number("zone_start_mm", 0, units::to_mm(c.design.length), false).value_or(0.0));
  f.zone_length = positive_length_m(
      r.number("zone_length_mm", 0, units::to_mm(c.design.length), false, true).value_or(50.0),
      "feed.zone_length_mm");
  if (f.zone_start + f.zone_length > c.design.length * (1 + 1e-12))
    throw InputError("feed.zone_length_mm", fmt_num(units::to_mm(f.zone_length)),
                     "a feed zone inside the deck (zone_start_mm + zone_length_mm <= length_mm)");
  f.drop_height = units::from_mm(r.number("drop_height_mm", 0, 1000, false).value_or(20.0));
  f.inlet_speed_m_s = r.number("inlet_speed_m_s", 0, 100, false).value_or(0.1);
  r.reject_unknown();
}

void read_run(const toml::table& root, Case& c) {
  TableReader r(section(root, "run", true), "run");
  auto& run = c.run;
  run.end_time_s = *r.number("end_time_s", 0, 1e6, true, true);
  run.steady_from_s = r.number("steady_from_s", 0, run.end_time_s, false, false, true).value_or(0.0);
  run.snapshot_every_s = r.number("snapshot_every_s", 0, kInf, false, true).value_or(0.05);
  run.checkpoint_every_s = r.number("checkpoint_every_s", 0, kInf, false, true).value_or(0.5);
  run.max_impact_speed_m_s = r.number("max_impact_speed_m_s", 0, 100, false, true).value_or(1.0);
  run.skin = positive_length_m(r.number("skin_mm", 0, 100, false, true).value_or(0.5), "run.skin_mm");
  run.segments = static_cast<int>(r.integer("segments", 1, 10000, false).value_or(10));
  run.seed = static_cast<std::uint64_t>(
      r.integer("seed", 0, std::numeric_limits<int64_t>::max(), false).value_or(1));
  const auto limits = time_step_limits(c.material, smallest_diameter(c.feed), run.max_impact_speed_m_s);
  // Extreme but in-range inputs (a density of 1e-300 kg/m3, a diameter of 1e-300 mm) make the sphere's
  // mass, and so the contact time and every time step, 0 or NaN: no step could run the case.
  if (!(std::isfinite(limits.stability) && limits.stability > 0 && std::isfinite(limits.recommended) &&
        limits.recommended > 0))
    throw InputError("run.time_step_s", fmt_num(limits.recommended) + " s (recommended)",
                     "a time step > 0: the contact time of the smallest sphere (feed.diameters_mm[0] = " +
                         fmt_num(units::to_mm(smallest_diameter(c.feed))) +
                         ", material.density_kg_m3 = " + fmt_num(c.material.density_kg_m3) +
                         ", material.young_pa = " + fmt_num(c.material.young_pa) +
                         ") must be a finite number of seconds > 0; use less extreme values");
  if (auto dt = r.number("time_step_s", 0, kInf, false, true)) {
    if (*dt > limits.stability) {
      throw InputError("run.time_step_s", fmt_num(*dt),
                       "at most the stability limit " + fmt_num(limits.stability) +
                           " s (Hertz contact time " + fmt_num(limits.contact_time) +
                           " s / 10, Rayleigh time " + fmt_num(limits.rayleigh) + " s / 2); recommended " +
                           fmt_num(limits.recommended) + " s");
    }
    run.time_step_s = *dt;
  } else {
    run.time_step_s = limits.recommended;
  }
  r.reject_unknown();
}

}  // namespace

Case parse_case(const std::string& toml_text, const std::string& origin) {
  static const std::set<std::string> kSections = {"deck",         "vibration", "material",
                                                  "deck_contact", "feed",      "run"};
  const toml::table root = detail::parse_toml(
      toml_text, origin, kSections, "one of [deck] [vibration] [material] [deck_contact] [feed] [run]");

  Case c;
  read_deck(root, c);
  read_vibration(root, c);
  read_material(root, c);
  read_feed(root, c);
  read_run(root, c);
  c.source_text = toml_text;
  return c;
}

Case load_case(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("case file", path, "a readable TOML file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_case(ss.str(), path);
}

}  // namespace sift::core
