// Kept apart from data_set.cpp: this is the only object that needs core::read_run (and so HDF5), and a
// static library pulls it into a program only when the program loads run files.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sift/calibration/data_set.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/run_file.hpp"

namespace sift::calibration {

DesignData from_run(const core::RunData& run, const std::string& source) {
  DesignData d;
  d.design = run.config.design;
  d.name = core::design_label(run, source);
  d.design.name = d.name;
  d.source = source;
  d.feed = run.config.feed;
  d.segments = std::max(1, run.config.run.segments);
  d.observed = run.passing;
  d.observed.design = d.design;
  for (const auto& a : run.attempts)
    d.attempts.push_back(
        {a.diameter, static_cast<double>(a.attempts), static_cast<double>(a.passes), a.p_dispersion});
  for (const auto& a : run.attempts)
    if (a.attempts_per_m > 0 && a.attempts_per_m_ci_low > 0 &&
        a.attempts_per_m_ci_high > a.attempts_per_m_ci_low)
      d.attempt_rates.push_back(
          {a.diameter, a.attempts_per_m, a.attempts_per_m_ci_low, a.attempts_per_m_ci_high});
  for (const auto& a : run.attempts) {
    // p: an interval of positive width (Wilson's, so also where no attempt of the kind passed); a rate:
    // positive with a positive interval (its residual is taken on the log scale).
    auto p_ok = [](const core::AttemptKindStats& k) {
      return k.attempts > 0 && std::isfinite(k.p) && k.p_ci_high > k.p_ci_low;
    };
    auto rate_ok = [](const core::AttemptKindStats& k) {
      return k.per_m > 0 && k.per_m_ci_low > 0 && k.per_m_ci_high > k.per_m_ci_low &&
             std::isfinite(k.per_m_ci_high);
    };
    AttemptKindPoint k;
    k.diameter = a.diameter;
    k.p_landing = {a.landing.p, a.landing.p_ci_low, a.landing.p_ci_high};
    k.p_crossing = {a.crossing.p, a.crossing.p_ci_low, a.crossing.p_ci_high};
    k.landings_per_m = {a.landing.per_m, a.landing.per_m_ci_low, a.landing.per_m_ci_high};
    k.crossings_per_m = {a.crossing.per_m, a.crossing.per_m_ci_low, a.crossing.per_m_ci_high};
    k.has_p_landing = p_ok(a.landing);
    k.has_p_crossing = p_ok(a.crossing);
    k.has_landings_per_m = rate_ok(a.landing);
    k.has_crossings_per_m = rate_ok(a.crossing);
    if (k.has_p_landing || k.has_p_crossing || k.has_landings_per_m || k.has_crossings_per_m)
      d.attempt_kinds.push_back(k);
  }
  return d;
}

std::vector<DesignData> load_inputs(const std::vector<std::string>& paths) {
  std::vector<DesignData> out;
  for (const auto& path : paths) {
    const auto ext = std::filesystem::path(path).extension().string();
    if (ext == ".csv" || ext == ".CSV") {
      auto part = load_csv(path);
      out.insert(out.end(), part.begin(), part.end());
    } else if (ext == ".json" || ext == ".JSON") {
      std::ifstream in(path, std::ios::binary);
      if (!in) throw core::InputError("input", path, "a readable passage probe result (sift passage --json)");
      std::ostringstream ss;
      ss << in.rdbuf();
      out.push_back(from_passage_json(ss.str(), path));
    } else {
      out.push_back(from_run(core::read_run(path), path));
    }
  }
  return out;
}

}  // namespace sift::calibration
