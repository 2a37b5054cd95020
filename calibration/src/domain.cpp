#include "sift/calibration/domain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "sift/core/errors.hpp"

namespace sift::calibration {
namespace {

using nlohmann::json;

// The variables a domain covers: the case file's design and operating keys that a model can read from a
// design and its feed, in file units. The feed enters per metre of width, the load a screen carries
// (the rate alone would differ between decks of different periodic widths at the same load).
struct Variable {
  const char* name;
  const char* unit;
  double (*get)(const core::ScreenDesign&, const core::Feed&);
  void (*set)(core::ScreenDesign&, core::Feed&, double);
};

constexpr double kDeg = 180.0 / 3.14159265358979323846;

const std::vector<Variable>& variables() {
  static const std::vector<Variable> v = {
      {"deck.aperture_x_mm", "mm", [](const auto& d, const auto&) { return 1e3 * d.aperture_x; },
       [](auto& d, auto&, double x) { d.aperture_x = 1e-3 * x; }},
      {"deck.aperture_y_mm", "mm", [](const auto& d, const auto&) { return 1e3 * d.aperture_y; },
       [](auto& d, auto&, double x) { d.aperture_y = 1e-3 * x; }},
      {"deck.bar_x_mm", "mm", [](const auto& d, const auto&) { return 1e3 * d.bar_x; },
       [](auto& d, auto&, double x) { d.bar_x = 1e-3 * x; }},
      {"deck.bar_y_mm", "mm", [](const auto& d, const auto&) { return 1e3 * d.bar_y; },
       [](auto& d, auto&, double x) { d.bar_y = 1e-3 * x; }},
      {"deck.length_mm", "mm", [](const auto& d, const auto&) { return 1e3 * d.length; },
       [](auto& d, auto&, double x) { d.length = 1e-3 * x; }},
      {"deck.thickness_mm", "mm", [](const auto& d, const auto&) { return 1e3 * d.thickness; },
       [](auto& d, auto&, double x) { d.thickness = 1e-3 * x; }},
      {"deck.incline_deg", "deg", [](const auto& d, const auto&) { return kDeg * d.incline_rad; },
       [](auto& d, auto&, double x) { d.incline_rad = x / kDeg; }},
      {"vibration.amplitude_mm", "mm", [](const auto& d, const auto&) { return 1e3 * d.amplitude; },
       [](auto& d, auto&, double x) { d.amplitude = 1e-3 * x; }},
      {"vibration.frequency_hz", "Hz", [](const auto& d, const auto&) { return d.frequency_hz; },
       [](auto& d, auto&, double x) { d.frequency_hz = x; }},
      {"vibration.angle_deg", "deg", [](const auto& d, const auto&) { return kDeg * d.vibration_angle_rad; },
       [](auto& d, auto&, double x) { d.vibration_angle_rad = x / kDeg; }},
      {"feed.rate_per_width_kg_s_m", "kg/(s m)",
       [](const auto& d, const auto& f) { return d.width > 0 ? f.mass_rate_kg_s / d.width : 0.0; },
       [](auto& d, auto& f, double x) { f.mass_rate_kg_s = x * d.width; }},
  };
  return v;
}

// Two values are the same design value when they agree to 1e-9 (relative; absolute near 0): what a
// case file's decimal text and its SI round trip keep.
bool same(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

bool moved(const core::PassingResult& a, const core::PassingResult& b) {
  constexpr double kTol = 1e-12;
  auto differ = [](double x, double y) {
    if (std::isnan(x) || std::isnan(y)) return std::isnan(x) != std::isnan(y);
    return std::abs(x - y) > kTol;
  };
  if (a.classes.size() != b.classes.size()) return true;
  for (std::size_t k = 0; k < a.classes.size(); ++k) {
    if (differ(a.classes[k].fraction_passing, b.classes[k].fraction_passing)) return true;
    const auto& x = a.classes[k].along_deck_fraction;
    const auto& y = b.classes[k].along_deck_fraction;
    if (x.size() != y.size()) return true;
    for (std::size_t s = 0; s < x.size(); ++s)
      if (differ(x[s], y[s])) return true;
  }
  return false;
}

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

double number_or(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw core::InputError(where + "." + key, j.contains(key) ? j[key].dump() : "(missing)", "a number");
  return j[key].get<double>();
}

}  // namespace

std::vector<std::pair<std::string, double>> domain_point(const core::ScreenDesign& design,
                                                         const core::Feed& feed) {
  std::vector<std::pair<std::string, double>> p;
  for (const auto& v : variables()) p.emplace_back(v.name, v.get(design, feed));
  return p;
}

std::vector<std::string> domain_units() {
  std::vector<std::string> u;
  for (const auto& v : variables()) u.emplace_back(v.unit);
  return u;
}

namespace {

// Whether the prediction responds to variable `i` around (design, feed), given the prediction there.
bool responds(const process_models::ModelEntry& model, std::span<const double> theta,
              const core::ScreenDesign& design, const core::Feed& feed, int segments,
              const core::PassingResult& base, std::size_t i) {
  const auto& v = variables()[i];
  core::ScreenDesign d = design;
  core::Feed f = feed;
  const double x = v.get(design, feed);
  v.set(d, f, x == 0 ? 1.0 : 1.05 * x);
  try {
    return moved(base, model.predict(d, f, theta, segments));
  } catch (const std::exception&) {
    return true;  // the model reads it (and refuses the moved value): it has a term for it
  }
}

}  // namespace

std::vector<bool> represented_variables(const process_models::ModelEntry& model,
                                        std::span<const double> theta, const core::ScreenDesign& design,
                                        const core::Feed& feed, int segments) {
  std::vector<bool> r;
  const auto base = model.predict(design, feed, theta, segments);
  for (std::size_t i = 0; i < variables().size(); ++i)
    r.push_back(responds(model, theta, design, feed, segments, base, i));
  return r;
}

FitDomain fit_domain(const process_models::ModelEntry& model, std::span<const double> theta,
                     const std::vector<DesignData>& data) {
  FitDomain dom;
  // Designs with passings only: a probe-only design constrains the single-particle law, not the screen.
  std::vector<const DesignData*> used;
  for (const auto& d : data)
    if (!d.observed.classes.empty()) used.push_back(&d);
  if (used.empty()) return dom;
  const auto& vars = variables();
  dom.variables.resize(vars.size());
  for (std::size_t i = 0; i < vars.size(); ++i) {
    dom.variables[i].name = vars[i].name;
    dom.variables[i].unit = vars[i].unit;
    dom.variables[i].min = std::numeric_limits<double>::infinity();
    dom.variables[i].max = -std::numeric_limits<double>::infinity();
  }
  dom.d_over_a_min = std::numeric_limits<double>::infinity();
  dom.d_over_a_max = -std::numeric_limits<double>::infinity();
  for (const auto* d : used) {
    dom.designs.push_back(d->name);
    for (std::size_t i = 0; i < vars.size(); ++i) {
      const double x = vars[i].get(d->design, d->feed);
      auto& v = dom.variables[i];
      v.values.push_back(x);
      v.min = std::min(v.min, x);
      v.max = std::max(v.max, x);
    }
    const double a = std::min(d->design.aperture_x, d->design.aperture_y);
    for (const auto& c : d->observed.classes) {
      if (!(c.diameter < a)) continue;
      dom.d_over_a_min = std::min(dom.d_over_a_min, c.diameter / a);
      dom.d_over_a_max = std::max(dom.d_over_a_max, c.diameter / a);
    }
  }
  if (!(dom.d_over_a_min <= dom.d_over_a_max)) dom.d_over_a_min = dom.d_over_a_max = 0;
  const auto rep = represented_variables(model, theta, used[0]->design, used[0]->feed, used[0]->segments);
  for (std::size_t i = 0; i < vars.size(); ++i) dom.variables[i].represented = rep[i];
  return dom;
}

double nearest_design_spans(const FitDomain& domain, const std::vector<std::pair<std::string, double>>& point,
                            std::size_t skip) {
  // Distance over the variables the data varied by more than 1 % of their size (a variable held at one
  // value, or at values that differ only by the rounding of a periodic width to whole pitches, has no
  // scale; where a prediction moves it, check_domain reports it instead).
  double best = INFINITY;
  bool any = false;
  for (std::size_t j = 0; j < domain.designs.size(); ++j) {
    // The held-out design and its replicates (one name at one point: seeds or repeats) are no other design.
    if (j == skip || (skip < domain.designs.size() && domain.designs[j] == domain.designs[skip] &&
                      std::all_of(domain.variables.begin(), domain.variables.end(), [&](const auto& v) {
                        return j < v.values.size() && skip < v.values.size() && v.values[j] == v.values[skip];
                      })))
      continue;
    any = true;
    double s = 0;
    for (const auto& v : domain.variables) {
      const double span = v.max - v.min;
      if (!(span > 0.01 * std::max(std::abs(v.min), std::abs(v.max))) || j >= v.values.size()) continue;
      const auto it =
          std::find_if(point.begin(), point.end(), [&](const auto& p) { return p.first == v.name; });
      if (it == point.end()) continue;
      s += std::pow((it->second - v.values[j]) / span, 2);
    }
    best = std::min(best, std::sqrt(s));
  }
  return any ? best : NAN;
}

std::vector<std::pair<std::string, double>> design_point(const FitDomain& domain, std::size_t j) {
  std::vector<std::pair<std::string, double>> p;
  for (const auto& v : domain.variables)
    if (j < v.values.size()) p.emplace_back(v.name, v.values[j]);
  return p;
}

DomainCheck check_domain(const FitDomain& domain, const process_models::ModelEntry& model,
                         std::span<const double> theta, const core::ScreenDesign& design,
                         const core::Feed& feed, int segments) {
  DomainCheck out;
  const auto point = domain_point(design, feed);
  // Only a value no calibration design had can be unrepresented, and only for a variable the fit did not
  // find the model responding to (a term of the model, found at the fit's first design, stays one): the
  // model is probed for those alone, so a sweep of 10,000 designs of a model with a term for every
  // variable costs no probe, and otherwise one probe per design and such variable.
  std::optional<core::PassingResult> base;
  bool outside = false, unrepresented = false;
  for (const auto& v : domain.variables) {
    const auto it =
        std::find_if(point.begin(), point.end(), [&](const auto& p) { return p.first == v.name; });
    if (it == point.end()) continue;  // a variable this sift no longer knows: nothing to say
    const std::size_t i = static_cast<std::size_t>(it - point.begin());
    const double x = it->second;
    const bool seen = std::any_of(v.values.begin(), v.values.end(), [&](double y) { return same(x, y); });
    VariableCheck c{v.name, v.unit, "", x, v.min, v.max, 0, 0};
    const double span = v.max - v.min;
    if (x > v.max && !same(x, v.max)) c.excess = x - v.max;
    if (x < v.min && !same(x, v.min)) c.excess = x - v.min;
    c.excess_spans = c.excess == 0 ? 0 : span > 0 ? c.excess / span : std::copysign(INFINITY, c.excess);
    bool represented = true;
    if (!seen && !v.represented) {
      if (!base) base = model.predict(design, feed, theta, segments);
      represented = responds(model, theta, design, feed, segments, *base, i);
    }
    if (!represented) {
      c.status = "not_represented";
      unrepresented = true;
    } else if (c.excess != 0) {
      c.status = "outside";
      outside = true;
    } else {
      continue;
    }
    out.variables.push_back(std::move(c));
  }
  const double a = std::min(design.aperture_x, design.aperture_y);
  for (const auto& cl : feed.classes) {
    ClassCheck c;
    c.diameter = cl.diameter;
    c.d_over_a = cl.diameter / a;
    c.passable = cl.diameter < a;
    c.inside = !c.passable || domain.empty() ||
               ((c.d_over_a >= domain.d_over_a_min || same(c.d_over_a, domain.d_over_a_min)) &&
                (c.d_over_a <= domain.d_over_a_max || same(c.d_over_a, domain.d_over_a_max)));
    if (!c.inside) outside = true;
    out.classes.push_back(c);
  }
  out.distance_spans = nearest_design_spans(domain, point);
  out.status = unrepresented ? "not_represented" : outside ? "outside" : "inside";
  return out;
}

json domain_to_json(const FitDomain& domain) {
  json vars = json::object();
  for (const auto& v : domain.variables)
    vars[v.name] = {{"unit", v.unit},
                    {"min", v.min},
                    {"max", v.max},
                    {"values", v.values},
                    {"represented", v.represented}};
  return {{"designs", domain.designs},
          {"variables", vars},
          {"d_over_a_min", domain.d_over_a_min},
          {"d_over_a_max", domain.d_over_a_max}};
}

FitDomain domain_from_json(const json& j, const std::string& origin) {
  const std::string where = origin + ": domain";
  if (!j.is_object() || !j.contains("designs") || !j["designs"].is_array() || !j.contains("variables") ||
      !j["variables"].is_object())
    throw core::InputError(where, j.dump().substr(0, 80),
                           "{designs: [...], variables: {...}, d_over_a_min, d_over_a_max}");
  FitDomain d;
  for (const auto& n : j["designs"]) {
    if (!n.is_string()) throw core::InputError(where + ".designs", n.dump(), "design names");
    d.designs.push_back(n.get<std::string>());
  }
  for (const auto& [name, v] : j["variables"].items()) {
    const std::string w = where + ".variables." + name;
    if (!v.is_object())
      throw core::InputError(w, v.dump().substr(0, 80), "{unit, min, max, values, represented}");
    DomainVariable dv;
    dv.name = name;
    dv.unit = v.contains("unit") && v["unit"].is_string() ? v["unit"].get<std::string>() : "";
    dv.min = number_or(v, "min", w);
    dv.max = number_or(v, "max", w);
    if (!(dv.min <= dv.max))
      throw core::InputError(w + ".max", fmt(dv.max), "a number >= min = " + fmt(dv.min));
    if (!v.contains("values") || !v["values"].is_array() || v["values"].size() != d.designs.size())
      throw core::InputError(w + ".values",
                             v.contains("values") ? v["values"].dump().substr(0, 80) : "(missing)",
                             "one number per design (" + std::to_string(d.designs.size()) + ")");
    for (const auto& x : v["values"]) {
      if (!x.is_number()) throw core::InputError(w + ".values", x.dump(), "numbers");
      dv.values.push_back(x.get<double>());
    }
    dv.represented =
        v.contains("represented") && v["represented"].is_boolean() && v["represented"].get<bool>();
    d.variables.push_back(std::move(dv));
  }
  // JSON objects have no order: back into the fixed order of domain_point, unknown names last.
  const auto rank = [](const std::string& name) {
    const auto& v = variables();
    const auto it = std::find_if(v.begin(), v.end(), [&](const Variable& x) { return name == x.name; });
    return static_cast<std::size_t>(it - v.begin());
  };
  std::stable_sort(
      d.variables.begin(), d.variables.end(),
      [&](const DomainVariable& a, const DomainVariable& b) { return rank(a.name) < rank(b.name); });
  d.d_over_a_min = number_or(j, "d_over_a_min", where);
  d.d_over_a_max = number_or(j, "d_over_a_max", where);
  return d;
}

json domain_check_json(const DomainCheck& check) {
  json vars = json::array();
  for (const auto& v : check.variables) {
    auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
    vars.push_back({{"name", v.name},
                    {"unit", v.unit},
                    {"status", v.status},
                    {"value", v.value},
                    {"min", v.min},
                    {"max", v.max},
                    {"excess", v.excess},
                    {"excess_spans", num(v.excess_spans)}});
  }
  return {
      {"status", check.status},
      {"distance_spans", std::isfinite(check.distance_spans) ? json(check.distance_spans) : json(nullptr)},
      {"variables", vars}};
}

std::string describe_domain(const DomainCheck& check) {
  if (check.status == "inside")
    return "inside the calibration domain (" + fmt(check.distance_spans) + " spans from the nearest design)";
  std::string s;
  for (const auto& v : check.variables) {
    s += s.empty() ? "" : "; ";
    if (v.status == "not_represented") {
      s += v.name + " = " + fmt(v.value) + " " + v.unit +
           " (the model has no term for it; the calibration saw " +
           (fmt(v.min) == fmt(v.max) ? fmt(v.min) : "[" + fmt(v.min) + ", " + fmt(v.max) + "]") + ")";
    } else {
      s += v.name + " = " + fmt(v.value) + " " + v.unit + " outside [" + fmt(v.min) + ", " + fmt(v.max) +
           "] by " + fmt(v.excess) + " " + v.unit;
    }
  }
  std::string classes;
  for (const auto& c : check.classes)
    if (!c.inside)
      classes += (classes.empty() ? "" : ", ") + fmt(1e3 * c.diameter) + " mm (d/a " + fmt(c.d_over_a) + ")";
  if (!classes.empty())
    s += (s.empty() ? "" : "; ") + std::string("classes beyond the calibrated d/a: ") + classes;
  return (check.status == "not_represented" ? "NOT REPRESENTED by the model: "
                                            : "OUTSIDE the calibration domain: ") +
         s;
}

}  // namespace sift::calibration
