#include "sift/core/case_schema.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"

namespace sift::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using units::from_deg;
using units::from_mm;

KeyRange make_range(double lo, double hi, bool lo_open, bool hi_open, std::string_view hi_key = {}) {
  KeyRange r;
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  r.hi_key = hi_key;
  return r;
}
KeyRange closed(double lo, double hi) {
  return make_range(lo, hi, false, false);
}
KeyRange open_closed(double lo, double hi) {
  return make_range(lo, hi, true, false);
}
// (0, inf): any positive finite number.
KeyRange positive() {
  return make_range(0, kInf, true, true);
}
// From lo to the value of another key.
KeyRange up_to(std::string_view hi_key, bool lo_open, bool hi_open) {
  return make_range(0, 0, lo_open, hi_open, hi_key);
}

CaseKey make_key(std::string_view section, std::string_view key, std::string_view unit) {
  CaseKey k;
  k.section = section;
  k.key = key;
  k.unit = unit;
  return k;
}

CaseKey required_number(std::string_view section, std::string_view key, std::string_view unit, KeyRange range,
                        std::string_view meaning, void (*set)(ScreenDesign&, double) = nullptr) {
  CaseKey k = make_key(section, key, unit);
  k.range = range;
  k.required = true;
  k.meaning = meaning;
  k.set_design = set;
  return k;
}

CaseKey optional_number(std::string_view section, std::string_view key, std::string_view unit, KeyRange range,
                        double fallback, std::string_view meaning) {
  CaseKey k = make_key(section, key, unit);
  k.range = range;
  k.default_value = fallback;
  k.meaning = meaning;
  return k;
}

// Particle-particle ([material]) and particle-deck ([deck_contact]) contacts have the same three keys. The
// meanings are literals: a CaseKey holds views of static text.
void add_surface_keys(std::vector<CaseKey>& t, std::string_view section) {
  const bool particles = section == "material";
  t.push_back(required_number(section, "sliding_friction", "—", closed(0, 10),
                              particles ? "mu_s between particles" : "mu_s between particle and deck"));
  t.push_back(required_number(section, "rolling_friction", "—", closed(0, 1),
                              particles ? "mu_r between particles" : "mu_r between particle and deck"));
  t.push_back(required_number(section, "damping_s", "s", closed(0, 1),
                              particles ? "normal damping time gamma_n of particle-particle contacts"
                                        : "normal damping time gamma_n of particle-deck contacts"));
}

std::vector<CaseKey> make_schema() {
  std::vector<CaseKey> t;
  // [deck]
  CaseKey name = make_key("deck", "name", "—");
  name.kind = KeyKind::kString;
  name.meaning = "label in reports and fits";
  t.push_back(name);
  t.push_back(required_number("deck", "aperture_x_mm", "mm", open_closed(0, 1000),
                              "aperture a_x across the flow (X)",
                              [](ScreenDesign& d, double v) { d.aperture_x = from_mm(v); }));
  t.push_back(required_number("deck", "aperture_y_mm", "mm", open_closed(0, 1000),
                              "aperture a_y along the flow (Y)",
                              [](ScreenDesign& d, double v) { d.aperture_y = from_mm(v); }));
  t.push_back(required_number("deck", "bar_x_mm", "mm", open_closed(0, 1000),
                              "bar b_x between apertures across",
                              [](ScreenDesign& d, double v) { d.bar_x = from_mm(v); }));
  t.push_back(required_number("deck", "bar_y_mm", "mm", open_closed(0, 1000),
                              "bar b_y between apertures along",
                              [](ScreenDesign& d, double v) { d.bar_y = from_mm(v); }));
  t.push_back(required_number("deck", "length_mm", "mm", open_closed(0, 1e5),
                              "deck length L from the feed end (y = 0) to the discharge end",
                              [](ScreenDesign& d, double v) { d.length = from_mm(v); }));
  // Not sweepable: a width must stay a whole number of pitches.
  CaseKey width = required_number("deck", "width_mm", "mm", open_closed(0, 1e5), "periodic width across");
  width.note = "a whole number of pitches a_x + b_x";
  t.push_back(width);
  t.push_back(required_number("deck", "thickness_mm", "mm", open_closed(0, 100), "plate thickness t",
                              [](ScreenDesign& d, double v) { d.thickness = from_mm(v); }));
  t.push_back(required_number("deck", "incline_deg", "deg", closed(-45, 45),
                              "incline of the deck to the horizontal",
                              [](ScreenDesign& d, double v) { d.incline_rad = from_deg(v); }));
  // [vibration]
  t.push_back(required_number("vibration", "amplitude_mm", "mm", closed(0, 100), "amplitude A of the stroke",
                              [](ScreenDesign& d, double v) { d.amplitude = from_mm(v); }));
  t.push_back(required_number("vibration", "frequency_hz", "Hz", closed(0, 1000), "frequency f of the stroke",
                              [](ScreenDesign& d, double v) { d.frequency_hz = v; }));
  t.push_back(required_number("vibration", "angle_deg", "deg", closed(0, 180),
                              "angle of the stroke to the deck surface (90 = normal)",
                              [](ScreenDesign& d, double v) { d.vibration_angle_rad = from_deg(v); }));
  // [material], [deck_contact]
  t.push_back(required_number("material", "density_kg_m3", "kg/m³", open_closed(0, 1e5), "particle density"));
  t.push_back(required_number("material", "young_pa", "Pa", open_closed(0, 1e13), "Young's modulus Y"));
  t.push_back(
      required_number("material", "poisson", "—", make_range(0, 0.5, false, true), "Poisson ratio sigma"));
  add_surface_keys(t, "material");
  add_surface_keys(t, "deck_contact");
  // [feed]
  // Sweepable: the operating models' bed depth follows the rate per width (docs/models.md).
  CaseKey rate = required_number("feed", "rate_kg_s", "kg/s", closed(0, 1000), "feed mass rate");
  rate.set_feed = [](Feed& f, double v) { f.mass_rate_kg_s = v; };
  t.push_back(rate);
  CaseKey diameters = required_number("feed", "diameters_mm", "mm", open_closed(0, 1000), "size classes");
  diameters.kind = KeyKind::kNumberArray;
  diameters.note = "increasing";
  t.push_back(diameters);
  CaseKey fractions =
      required_number("feed", "mass_fractions", "—", closed(0, 1), "mass fraction of each class");
  fractions.kind = KeyKind::kNumberArray;
  fractions.note = "one per diameter, sum 1";
  t.push_back(fractions);
  t.push_back(optional_number("feed", "zone_start_mm", "mm", up_to("deck.length_mm", false, false), 0,
                              "start of the feed zone along Y"));
  CaseKey zone = optional_number("feed", "zone_length_mm", "mm", up_to("deck.length_mm", true, false), 50,
                                 "length of the feed zone along Y");
  zone.note = "zone_start_mm + zone_length_mm ≤ deck.length_mm";
  t.push_back(zone);
  t.push_back(
      optional_number("feed", "drop_height_mm", "mm", closed(0, 1000), 20, "release height above the deck"));
  t.push_back(
      optional_number("feed", "inlet_speed_m_s", "m/s", closed(0, 100), 0.1, "downward speed at release"));
  // [run]
  t.push_back(required_number("run", "end_time_s", "s", open_closed(0, 1e6), "simulated time"));
  CaseKey dt = make_key("run", "time_step_s", "s");
  dt.range = positive();
  dt.note = "at most the stability limit";
  dt.default_note = "automatic";
  dt.meaning = "DEM time step (docs/physics.md)";
  t.push_back(dt);
  t.push_back(optional_number("run", "steady_from_s", "s", up_to("run.end_time_s", false, true), 0,
                              "passings and attempt statistics are taken from here to the end"));
  t.push_back(optional_number("run", "snapshot_every_s", "s", positive(), 0.05,
                              "particle snapshots in the run file"));
  t.push_back(
      optional_number("run", "checkpoint_every_s", "s", positive(), 0.5, "checkpoints of the run file"));
  t.push_back(optional_number("run", "max_impact_speed_m_s", "m/s", open_closed(0, 100), 1,
                              "the impact speed the automatic time step must resolve"));
  t.push_back(optional_number("run", "skin_mm", "mm", open_closed(0, 100), 0.5,
                              "Verlet skin of the neighbour lists"));
  CaseKey segments = optional_number("run", "segments", "—", closed(1, 10000), 10,
                                     "deck segments of the along-deck passing distribution");
  segments.kind = KeyKind::kInteger;
  t.push_back(segments);
  // TOML integers are int64: inf stands for "as large as the file can write".
  CaseKey seed = optional_number("run", "seed", "—", make_range(0, kInf, false, true), 1, "random seed");
  seed.kind = KeyKind::kInteger;
  t.push_back(seed);
  // No default: absent, the run goes to end_time_s. Above 50 pp the rule would hold for a class with no
  // leaving particle at all (its interval is [0, 100] %).
  CaseKey stop = make_key("run", "stop_when_ci_pp", "pp");
  stop.range = open_closed(0, 50);
  stop.default_note = "off";
  stop.note = "checked at checkpoints in the steady window";
  stop.meaning =
      "end the run once every passable class's 95 % interval of % passing has a half-width below this and "
      "the outflow is steady (docs/physics.md)";
  t.push_back(stop);
  return t;
}

}  // namespace

bool KeyRange::contains(double v, double hi_value) const {
  return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi_value : v <= hi_value);
}

std::string CaseKey::field() const {
  return std::string(section) + "." + std::string(key);
}

const std::vector<CaseKey>& case_schema() {
  static const std::vector<CaseKey> schema = make_schema();
  return schema;
}

const CaseKey* find_case_key(std::string_view field) {
  for (const auto& k : case_schema())
    if (field.size() == k.section.size() + 1 + k.key.size() &&
        field.substr(0, k.section.size()) == k.section && field[k.section.size()] == '.' &&
        field.substr(k.section.size() + 1) == k.key)
      return &k;
  return nullptr;
}

const CaseKey& case_key(std::string_view section, std::string_view key) {
  for (const auto& k : case_schema())
    if (k.section == section && k.key == key) return k;
  throw std::out_of_range("no case key " + std::string(section) + "." + std::string(key) + " in the schema");
}

std::vector<const CaseKey*> sweepable_keys() {
  std::vector<const CaseKey*> out;
  for (const auto& k : case_schema())
    if (k.sweepable()) out.push_back(&k);
  return out;
}

std::string format_number(double v) {
  return detail::fmt_num(v);  // the InputError's own format ("inf" for infinity, as iostreams write it)
}

std::string format_range(const KeyRange& r, std::optional<double> hi_value) {
  const std::string hi = r.hi_key.empty() ? format_number(r.hi)
                         : hi_value       ? format_number(*hi_value)
                                          : std::string(r.hi_key);
  return std::string(r.lo_open ? "(" : "[") + format_number(r.lo) + ", " + hi + (r.hi_open ? ")" : "]");
}

std::string guide_range_text(const CaseKey& k) {
  std::string s = k.kind == KeyKind::kString        ? std::string("string")
                  : k.kind == KeyKind::kNumberArray ? "each in " + format_range(k.range)
                                                    : format_range(k.range);
  if (!k.note.empty()) s += ", " + std::string(k.note);
  if (!k.required) {
    s += "; default ";
    s += k.default_value          ? format_number(*k.default_value)
         : k.default_note.empty() ? std::string("empty")
                                  : std::string(k.default_note);
  }
  return s;
}

}  // namespace sift::core
