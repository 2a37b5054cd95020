#include "sift/io/case.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sift/core/case_schema.hpp"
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

// The values read so far, by field ("deck.length_mm") and in the key's unit: where the schema bounds a key by
// another (feed.zone_start_mm <= deck.length_mm), the bound is looked up here, so that key is read first.
using ReadValues = std::map<std::string, double, std::less<>>;

// int64 bounds of an integer key's range (an infinite end: as far as TOML's int64 goes).
std::int64_t integer_bound(double x, bool open, std::int64_t step) {
  if (std::isinf(x))
    return x > 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(x) + (open ? step : 0);
}

/// One section, each key read with the range, required flag and default that case_schema() gives it.
class SectionReader {
 public:
  SectionReader(const toml::table& root, std::string_view name, ReadValues& seen)
      : name_(name), r_(section(root, name_, true), name_), seen_(seen) {}

  /// The key's value in its unit: as given, else its default; nullopt for an absent key the loader derives.
  std::optional<double> number(std::string_view key) {
    const CaseKey& k = case_key(name_, key);
    const double hi = upper_bound(k);
    auto v = r_.number(std::string(key), k.range.lo, hi, k.required, k.range.lo_open, k.range.hi_open);
    if (!v) v = k.default_value;
    if (!v) return v;
    // A length that must be > 0 in mm must be so in m too.
    if (k.unit == "mm" && k.range.lo_open && k.range.lo == 0) positive_length_m(*v, k.field());
    seen_[k.field()] = *v;
    return v;
  }
  /// The value of a required or defaulted key (a std::bad_optional_access for one the loader derives).
  double value(std::string_view key) { return number(key).value(); }
  /// Reads each key of the section that sets a design (a sweepable one) and sets it with the schema's
  /// setter, the one `predict --vary` uses.
  void design_keys(ScreenDesign& d) {
    for (const CaseKey* k : sweepable_keys())
      if (k->section == name_ && k->set_design) k->set_design(d, value(k->key));
  }
  std::int64_t integer(std::string_view key) {
    const CaseKey& k = case_key(name_, key);
    const auto v = r_.integer(std::string(key), integer_bound(k.range.lo, k.range.lo_open, 1),
                              integer_bound(k.range.hi, k.range.hi_open, -1), k.required,
                              "an integer in " + format_range(k.range));
    return v ? *v : static_cast<std::int64_t>(k.default_value.value());
  }
  std::vector<double> numbers(std::string_view key) {
    const CaseKey& k = case_key(name_, key);
    return r_.numbers(std::string(key), k.range.lo, upper_bound(k), k.range.lo_open, k.range.hi_open);
  }
  std::string string(std::string_view key) { return r_.string(std::string(key)).value_or(""); }
  void finish() const { r_.reject_unknown(); }

 private:
  double upper_bound(const CaseKey& k) const {
    if (k.range.hi_key.empty()) return k.range.hi;
    const auto it = seen_.find(k.range.hi_key);
    if (it == seen_.end())
      throw std::logic_error(k.field() + " is read before " + std::string(k.range.hi_key) + ", its bound");
    return it->second;
  }
  std::string name_;
  TableReader r_;
  ReadValues& seen_;
};

void read_deck(const toml::table& root, Case& c, ReadValues& seen) {
  SectionReader r(root, "deck", seen);
  auto& d = c.design;
  d.name = r.string("name");
  r.design_keys(d);
  d.width = units::from_mm(r.value("width_mm"));
  // X is periodic: the width must hold a whole number of pitches, or the hole lattice would not close.
  const double n = d.width / d.pitch_x();
  const double nearest = std::max(1.0, std::round(n));
  if (std::abs(n - nearest) > 1e-6 * nearest) {
    throw InputError(
        "deck.width_mm", fmt_num(seen.at("deck.width_mm")),
        "a whole multiple of the pitch aperture_x_mm + bar_x_mm = " + fmt_num(units::to_mm(d.pitch_x())) +
            " mm (nearest: " + fmt_num(units::to_mm(nearest * d.pitch_x())) + " mm)");
  }
  r.finish();
}

void read_vibration(const toml::table& root, Case& c, ReadValues& seen) {
  SectionReader r(root, "vibration", seen);
  r.design_keys(c.design);
  r.finish();
}

SurfaceProperties read_surface(SectionReader& r) {
  SurfaceProperties s;
  s.sliding_friction = r.value("sliding_friction");
  s.rolling_friction = r.value("rolling_friction");
  s.damping_s = r.value("damping_s");
  return s;
}

void read_material(const toml::table& root, Case& c, ReadValues& seen) {
  SectionReader r(root, "material", seen);
  auto& m = c.material;
  m.density_kg_m3 = r.value("density_kg_m3");
  m.young_pa = r.value("young_pa");
  m.poisson = r.value("poisson");
  m.surface = read_surface(r);
  r.finish();
  SectionReader w(root, "deck_contact", seen);
  c.deck_surface = read_surface(w);
  w.finish();
}

void read_feed(const toml::table& root, Case& c, ReadValues& seen) {
  SectionReader r(root, "feed", seen);
  auto& f = c.feed;
  f.mass_rate_kg_s = r.value("rate_kg_s");
  const auto d = r.numbers("diameters_mm");
  const auto w = r.numbers("mass_fractions");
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
  f.zone_start = units::from_mm(r.value("zone_start_mm"));
  f.zone_length = units::from_mm(r.value("zone_length_mm"));
  if (f.zone_start + f.zone_length > c.design.length * (1 + 1e-12))
    throw InputError("feed.zone_length_mm", fmt_num(units::to_mm(f.zone_length)),
                     "a feed zone inside the deck (zone_start_mm + zone_length_mm <= length_mm)");
  f.drop_height = units::from_mm(r.value("drop_height_mm"));
  f.inlet_speed_m_s = r.value("inlet_speed_m_s");
  r.finish();
}

void read_run(const toml::table& root, Case& c, ReadValues& seen) {
  SectionReader r(root, "run", seen);
  auto& run = c.run;
  run.end_time_s = r.value("end_time_s");
  run.steady_from_s = r.value("steady_from_s");
  run.snapshot_every_s = r.value("snapshot_every_s");
  run.checkpoint_every_s = r.value("checkpoint_every_s");
  run.max_impact_speed_m_s = r.value("max_impact_speed_m_s");
  run.skin = units::from_mm(r.value("skin_mm"));
  run.segments = static_cast<int>(r.integer("segments"));
  run.seed = static_cast<std::uint64_t>(r.integer("seed"));
  // Absent: off (no default), the run goes to end_time_s as before the rule existed.
  if (auto stop = r.number("stop_when_ci_pp")) run.stop.ci_half_width_pp = *stop;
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
  // Absent, the time step is the recommended one (case_schema: "default automatic").
  if (auto dt = r.number("time_step_s")) {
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
  r.finish();
}

}  // namespace

Case parse_case(const std::string& toml_text, const std::string& origin) {
  static const std::set<std::string> kSections = {"deck",         "vibration", "material",
                                                  "deck_contact", "feed",      "run"};
  const toml::table root = detail::parse_toml(
      toml_text, origin, kSections, "one of [deck] [vibration] [material] [deck_contact] [feed] [run]");

  Case c;
  ReadValues seen;
  read_deck(root, c, seen);
  read_vibration(root, c, seen);
  read_material(root, c, seen);
  read_feed(root, c, seen);
  read_run(root, c, seen);
  c.source_text = toml_text;
  return c;
}

Case load_case(const std::string& path) {
  return parse_case(detail::read_toml_file(path, "case file"), path);
}

}  // namespace sift::core
