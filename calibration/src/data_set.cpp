#include "sift/calibration/data_set.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/case.hpp"

namespace sift::calibration {

DesignData from_measured(const core::MeasuredDesign& m, const std::string& source) {
  DesignData d;
  d.name = m.design.name;
  d.source = source;
  d.design = m.design;
  d.feed = m.feed;
  d.segments = std::max(1, m.segments);
  d.observed = m.passing;
  return d;
}

namespace {

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

// Member `key` of the JSON object `obj` as a number in [lo, hi] (`fallback` when absent), or an InputError
// naming `where`.key: a value of another JSON type or out of range is refused, never converted.
double number_in(const nlohmann::json& obj, const char* key, const std::string& where, double lo, double hi,
                 std::optional<double> fallback) {
  const std::string field = where + "." + key;
  const std::string allowed = "a number in [" + fmt(lo) + ", " + fmt(hi) + "]";
  if (!obj.contains(key)) {
    if (fallback) return *fallback;
    throw core::InputError(field, "(missing)", allowed);
  }
  const auto& v = obj[key];
  if (!v.is_number()) throw core::InputError(field, v.dump().substr(0, 80), allowed);
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi)) throw core::InputError(field, fmt(x), allowed);
  return x;
}

bool flag(const nlohmann::json& obj, const char* key, const std::string& where) {
  if (!obj.contains(key)) return false;
  const auto& v = obj[key];
  if (!v.is_boolean()) throw core::InputError(where + ": " + key, v.dump().substr(0, 80), "true or false");
  return v.get<bool>();
}

}  // namespace

DesignData from_passage_json(const std::string& text, const std::string& origin) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond double's range (1e400): docs/testing.md, "Fuzzing".
    throw core::InputError(origin, "(not JSON)",
                           std::string("the output of sift passage --json: ") + e.what());
  }
  if (!j.is_object() || !j.contains("case_toml") || !j["case_toml"].is_string() || !j.contains("results") ||
      !j["results"].is_array())
    throw core::InputError(origin, "(no case_toml or results)",
                           "the output of sift passage --json (with case_toml and results)");
  const core::Case c = core::parse_case(j["case_toml"].get<std::string>(), origin + ":case_toml");
  if (flag(j, "static", origin) || flag(j, "vertical", origin))
    throw core::InputError(origin + ": static/vertical", "true",
                           "a probe in the case's own approach (no --static, no --vertical): the bed's "
                           "attempts are made on the vibrating, inclined deck");
  DesignData d;
  d.design = c.design;
  d.name = (c.design.name.empty() ? std::string("probe") : c.design.name) + " (probe)";
  d.design.name = d.name;
  d.source = origin;
  d.feed = c.feed;
  d.segments = std::max(1, c.run.segments);
  // Counts are whole numbers of particles; 2^53 is where a double stops holding every one of them.
  constexpr double kMaxCount = 9007199254740992.0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const auto& r : j["results"]) {
    const std::string where = origin + ": results[" + std::to_string(d.probe.size()) + "]";
    if (!r.is_object() || !r.contains("diameter_mm") || !r.contains("hazard") || !r["hazard"].is_array())
      throw core::InputError(where, "(no diameter_mm or hazard)", "a passage result with its life table");
    AttemptPoint a;
    // As a case's feed diameters: (0, 1000] mm.
    const double d_mm = number_in(r, "diameter_mm", where, 0, 1000, std::nullopt);
    if (!(d_mm > 0)) throw core::InputError(where + ".diameter_mm", fmt(d_mm), "a number in (0, 1000]");
    a.diameter = core::units::from_mm(d_mm);
    std::size_t row = 0;
    for (const auto& h : r["hazard"]) {
      const std::string hw = where + ".hazard[" + std::to_string(row++) + "]";
      if (!h.is_object()) throw core::InputError(hw, h.dump().substr(0, 80), "an object {at_risk, passes}");
      const double at_risk = number_in(h, "at_risk", hw, 0, kMaxCount, 0.0);
      const double passes = number_in(h, "passes", hw, 0, at_risk, 0.0);
      a.attempts += at_risk;
      a.passes += passes;
    }
    if (!(a.attempts <= kMaxCount))
      throw core::InputError(where + ".hazard", fmt(a.attempts) + " attempts in all",
                             "at most " + fmt(kMaxCount));
    a.dispersion = number_in(r, "p_dispersion", where, 1, kInf, 1.0);
    if (!std::isfinite(a.dispersion))
      throw core::InputError(where + ".p_dispersion", fmt(a.dispersion), "a finite number >= 1");
    d.probe.push_back(a);
  }
  return d;
}

std::vector<DesignData> load_csv(const std::string& path) {
  std::vector<DesignData> out;
  for (const auto& m : core::read_measured_csv(path)) out.push_back(from_measured(m, path));
  return out;
}

}  // namespace sift::calibration
