#include "sift/calibration/data_set.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "sift/core/case.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"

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

DesignData from_passage_json(const std::string& text, const std::string& origin) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw core::InputError(origin, "(not JSON)",
                           std::string("the output of sift passage --json: ") + e.what());
  }
  if (!j.is_object() || !j.contains("case_toml") || !j["case_toml"].is_string() || !j.contains("results") ||
      !j["results"].is_array())
    throw core::InputError(origin, "(no case_toml or results)",
                           "the output of sift passage --json (with case_toml and results)");
  const core::Case c = core::parse_case(j["case_toml"].get<std::string>(), origin + ":case_toml");
  if (j.value("static", false) || j.value("vertical", false))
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
  for (const auto& r : j["results"]) {
    const std::string where = origin + ": results[" + std::to_string(d.probe.size()) + "]";
    if (!r.contains("diameter_mm") || !r["diameter_mm"].is_number() || !r.contains("hazard") ||
        !r["hazard"].is_array())
      throw core::InputError(where, "(no diameter_mm or hazard)", "a passage result with its life table");
    AttemptPoint a;
    a.diameter = core::units::from_mm(r["diameter_mm"].get<double>());
    for (const auto& h : r["hazard"]) {
      a.attempts += h.value("at_risk", 0.0);
      a.passes += h.value("passes", 0.0);
    }
    a.dispersion = r.value("p_dispersion", 1.0);
    if (!(a.dispersion >= 1.0))
      throw core::InputError(where + ".p_dispersion", std::to_string(a.dispersion), ">= 1");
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
