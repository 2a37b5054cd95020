// The JSON of a run's statistics (sift/workflows/run_json.hpp).
#include "sift/workflows/run_json.hpp"

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/case.hpp"
#include "sift/stats/attempt_stats.hpp"

namespace sift::workflows {

nlohmann::json hazard_json(std::span<const core::HazardRow> rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& h : rows)
    a.push_back({{"attempt", h.attempt},
                 {"at_risk", h.at_risk},
                 {"passes", h.passes},
                 {"hazard", number(h.hazard)},
                 {"ci_low", number(h.ci_low)},
                 {"ci_high", number(h.ci_high)}});
  return a;
}

nlohmann::json window_json(const core::WindowChecks& w) {
  return {{"window_s", w.window_s},
          {"feed_rate_kg_s", w.feed_rate_kg_s},
          {"fed_rate_kg_s", w.fed_rate_kg_s},
          {"outflow_rate_kg_s", w.outflow_rate_kg_s},
          {"outflow_to_feed", number(w.outflow_to_feed)},
          {"steady_within_5_percent", w.steady},
          {"min_leaving_passable", number(w.min_leaving_passable)},
          {"min_leaving_diameter_mm", core::units::to_mm(w.min_leaving_diameter)},
          {"at_least_2000_leaving", w.enough_leaving}};
}

namespace {

nlohmann::json numbers(std::span<const double> v, double scale = 1.0) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(number(x * scale));
  return a;
}

}  // namespace

nlohmann::json bed_json(const core::BedProfile& b, const core::ScreenDesign& design,
                        const core::Material& material, int segments) {
  std::vector<double> centre(static_cast<std::size_t>(segments));
  for (std::size_t k = 0; k < centre.size(); ++k)
    centre[k] = (static_cast<double>(k) + 0.5) * design.length / segments;
  std::vector<double> depth_d(b.depth_m.size());
  for (std::size_t k = 0; k < depth_d.size(); ++k) depth_d[k] = b.depth_m[k] / b.mean_diameter_m[k];
  std::vector<double> solid(b.holdup_kg_m2.size());
  for (std::size_t k = 0; k < solid.size(); ++k) solid[k] = b.holdup_kg_m2[k] / material.density_kg_m3;
  return {{"frames", b.frames},
          {"segment_centre_mm", numbers(centre, 1e3)},
          {"holdup_kg_m2", numbers(b.holdup_kg_m2)},
          {"depth_mm", numbers(b.depth_m, 1e3)},
          {"depth_diameters", numbers(depth_d)},
          {"solid_depth_mm", numbers(solid, 1e3)},
          {"mean_diameter_mm", numbers(b.mean_diameter_m, 1e3)},
          {"mass_flow_kg_s", numbers(b.mass_flow_kg_s)},
          {"transport_speed_m_s", numbers(b.transport_speed_m_s)},
          {"mean_depth_mm", number(b.mean_depth_m * 1e3)},
          {"mean_transport_speed_m_s", number(b.transport_speed_m_s_mean)},
          {"bulk_density_kg_m3", number(b.bulk_density_kg_m3)}};
}

nlohmann::json run_json(const core::RunData& r) {
  nlohmann::json classes = nlohmann::json::array();
  for (std::size_t k = 0; k < r.passing.classes.size(); ++k) {
    const auto& p = r.passing.classes[k];
    const auto& a = r.attempts.at(k);
    nlohmann::json along = nlohmann::json::array();
    for (double f : p.along_deck_fraction) along.push_back(number(f));
    const core::Interval ci =
        core::dispersed_wilson_interval(p.fraction_passing, core::binomial_trials(p), p.dispersion);
    classes.push_back({
        {"diameter_mm", core::units::to_mm(p.diameter)},
        {"fed_count", static_cast<std::int64_t>(p.fed_count)},
        {"fed_mass_kg", p.fed_mass_kg},
        {"passed_count", static_cast<std::int64_t>(p.passed_count)},
        {"passed_mass_kg", p.passed_mass_kg},
        {"leaving_count", static_cast<std::int64_t>(p.leaving_count)},
        {"leaving_mass_kg", p.leaving_mass_kg},
        {"percent_passing", 100.0 * p.fraction_passing},
        {"percent_passing_ci_low", 100.0 * ci.low},
        {"percent_passing_ci_high", 100.0 * ci.high},
        {"passing_dispersion", p.dispersion},
        {"attempts", a.attempts},
        {"passes", a.passes},
        {"p_single_attempt", number(a.p_single_attempt)},
        {"p_ci_low", number(a.p_ci_low)},
        {"p_ci_high", number(a.p_ci_high)},
        {"p_per_attempt", number(a.p_single_attempt)},
        {"p_per_attempt_ci_low", number(a.p_ci_low)},
        {"p_per_attempt_ci_high", number(a.p_ci_high)},
        {"p_dispersion", a.p_dispersion},
        {"hazard", hazard_json(a.hazard)},
        {"life_table_particles", a.life_table_particles},
        {"constant_hazard_p_value", number(a.constant_hazard_p_value)},
        {"constant_hazard_dof", a.constant_hazard_dof},
        {"mean_attempts_to_pass", number(a.mean_attempts_to_pass)},
        {"attempts_to_pass_histogram", a.attempts_to_pass_histogram},
        {"geometric_law_p_value", number(a.geometric_law_p_value)},
        {"attempts_per_m", number(a.attempts_per_m)},
        {"attempts_per_m_ci_low", number(a.attempts_per_m_ci_low)},
        {"attempts_per_m_ci_high", number(a.attempts_per_m_ci_high)},
        {"mean_residence_time_s", number(a.mean_residence_time_s)},
        {"along_deck_fraction", along},
        {"attempts_per_m_by_segment",
         k < r.bed.attempts_per_m.size() ? numbers(r.bed.attempts_per_m[k]) : nlohmann::json::array()},
        {"p_per_attempt_by_segment",
         k < r.bed.p_per_attempt.size() ? numbers(r.bed.p_per_attempt[k]) : nlohmann::json::array()},
        {"closed_attempts_by_segment",
         k < r.bed.closed_attempts.size() ? numbers(r.bed.closed_attempts[k]) : nlohmann::json::array()},
    });
    // The attempts by kind (docs/physics.md, "Landings and crossings"): landings, landing_passes,
    // p_landing(_ci_low/high), landings_per_m(_ci_low/high), and the same for crossings.
    for (const auto& [ks, name] :
         {std::pair{&a.landing, std::string("landing")}, {&a.crossing, "crossing"}}) {
      auto& c = classes.back();
      c[name + "s"] = ks->attempts;
      c[name + "_passes"] = ks->passes;
      c["p_" + name] = number(ks->p);
      c["p_" + name + "_ci_low"] = number(ks->p_ci_low);
      c["p_" + name + "_ci_high"] = number(ks->p_ci_high);
      c[name + "s_per_m"] = number(ks->per_m);
      c[name + "s_per_m_ci_low"] = number(ks->per_m_ci_low);
      c[name + "s_per_m_ci_high"] = number(ks->per_m_ci_high);
    }
  }
  nlohmann::json summary = nlohmann::json::array();
  for (const auto& c : r.summary)
    summary.push_back({{"diameter_mm", core::units::to_mm(c.diameter)},
                       {"fed_count", c.fed_count},
                       {"undersize_count", c.undersize_count},
                       {"oversize_count", c.oversize_count},
                       {"on_deck_count", c.on_deck_count},
                       {"fed_mass_kg", c.fed_mass_kg},
                       {"undersize_mass_kg", c.undersize_mass_kg},
                       {"oversize_mass_kg", c.oversize_mass_kg},
                       {"on_deck_mass_kg", c.on_deck_mass_kg}});
  return {{"run_file", nullptr},  // filled by the caller
          {"design", r.passing.design.name},
          {"seed", r.seed},
          {"time_step_s", r.time_step_s},
          {"case_toml", r.config.source_text},
          {"run_summary", summary},
          {"steady_from_s", r.config.run.steady_from_s},
          {"end_time_s", r.end_time_s},
          {"segments", r.config.run.segments},
          {"mass_balance_error_kg", number(r.mass_balance_error_kg)},
          {"steady_window", window_json(core::check_window(r))},
          // The stop rule (run.stop_when_ci_pp; null: off): whether it ended the run before the case's
          // end time, and when; the statistics above are then over the window up to stop_time_s.
          {"stop_when_ci_pp", r.config.run.stop.on() ? nlohmann::json(r.config.run.stop.ci_half_width_pp)
                                                     : nlohmann::json(nullptr)},
          {"stopped_by_rule", r.stopped_by_rule},
          {"stop_time_s", number(r.stop_time_s)},
          {"case_end_time_s", r.config.run.end_time_s},
          // The bed over the steady window per deck segment (docs/physics.md, "Bed quantities").
          {"bed", bed_json(r.bed, r.config.design, r.config.material, r.config.run.segments)},
          {"classes", classes}};
}

namespace {

double real(const nlohmann::json& j, const char* key) {
  if (!j.contains(key))
    throw core::InputError(std::string("summary.") + key, "(missing)", "a number or null");
  const auto& v = j[key];
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) throw core::InputError(std::string("summary.") + key, v.dump(), "a number or null");
  return v.get<double>();
}

double real(const nlohmann::json& j, const std::string& key) {
  return real(j, key.c_str());
}

std::vector<double> reals(const nlohmann::json& j, const char* key, double scale = 1.0) {
  std::vector<double> v;
  if (!j.contains(key)) return v;
  for (const auto& x : j.at(key))
    v.push_back(x.is_null() ? std::numeric_limits<double>::quiet_NaN() : x.get<double>() * scale);
  return v;
}

// Absent from summaries written before the bed quantities: an empty profile (frames = 0).
core::BedProfile bed_from_json(const nlohmann::json& j) {
  core::BedProfile b;
  if (!j.contains("bed")) return b;
  const auto& e = j.at("bed");
  b.frames = e.at("frames").get<int>();
  b.holdup_kg_m2 = reals(e, "holdup_kg_m2");
  b.depth_m = reals(e, "depth_mm", 1e-3);
  b.mean_diameter_m = reals(e, "mean_diameter_mm", 1e-3);
  b.mass_flow_kg_s = reals(e, "mass_flow_kg_s");
  b.transport_speed_m_s = reals(e, "transport_speed_m_s");
  b.mean_depth_m = real(e, "mean_depth_mm") * 1e-3;
  b.transport_speed_m_s_mean = real(e, "mean_transport_speed_m_s");
  b.bulk_density_kg_m3 = real(e, "bulk_density_kg_m3");
  for (const auto& c : j.at("classes")) {
    b.attempts_per_m.push_back(reals(c, "attempts_per_m_by_segment"));
    // Empty for summaries written before the p along the deck (2026-12-25).
    b.p_per_attempt.push_back(reals(c, "p_per_attempt_by_segment"));
    b.closed_attempts.push_back(reals(c, "closed_attempts_by_segment"));
  }
  return b;
}

}  // namespace

core::RunData run_from_json(const nlohmann::json& j, const std::string& origin) {
  core::RunData r;
  try {
    r.config = core::parse_case(j.at("case_toml").get<std::string>(), origin + ":case_toml");
    r.seed = j.at("seed").get<std::uint64_t>();
    r.time_step_s = j.at("time_step_s").get<double>();
    r.end_time_s = j.at("end_time_s").get<double>();
    r.config.run.seed = r.seed;
    r.config.run.time_step_s = r.time_step_s;
    r.config.run.steady_from_s = j.at("steady_from_s").get<double>();
    r.config.run.segments = j.at("segments").get<int>();
    r.mass_balance_error_kg = real(j, "mass_balance_error_kg");
    // Absent from summaries written before the stop rule: those runs went to their end time.
    if (j.contains("stopped_by_rule")) r.stopped_by_rule = j.at("stopped_by_rule").get<bool>();
    if (j.contains("stop_time_s")) r.stop_time_s = real(j, "stop_time_s");
    for (const auto& c : j.at("run_summary"))
      r.summary.push_back({core::units::from_mm(c.at("diameter_mm").get<double>()),
                           c.at("fed_count").get<std::int64_t>(), c.at("undersize_count").get<std::int64_t>(),
                           c.at("oversize_count").get<std::int64_t>(),
                           c.at("on_deck_count").get<std::int64_t>(), c.at("fed_mass_kg").get<double>(),
                           c.at("undersize_mass_kg").get<double>(), c.at("oversize_mass_kg").get<double>(),
                           c.at("on_deck_mass_kg").get<double>()});
    r.passing.design = r.config.design;
    for (const auto& c : j.at("classes")) {
      core::ClassPassing p;
      p.diameter = core::units::from_mm(c.at("diameter_mm").get<double>());
      p.fed_count = c.at("fed_count").get<double>();
      p.fed_mass_kg = c.at("fed_mass_kg").get<double>();
      p.passed_count = c.at("passed_count").get<double>();
      p.passed_mass_kg = c.at("passed_mass_kg").get<double>();
      p.leaving_count = c.at("leaving_count").get<double>();
      p.leaving_mass_kg = c.at("leaving_mass_kg").get<double>();
      p.fraction_passing = c.at("percent_passing").get<double>() / 100.0;
      p.dispersion = c.at("passing_dispersion").get<double>();
      for (const auto& f : c.at("along_deck_fraction"))
        p.along_deck_fraction.push_back(f.is_null() ? 0.0 : f.get<double>());
      r.passing.classes.push_back(std::move(p));
      core::AttemptClassStats a;
      a.diameter = r.passing.classes.back().diameter;
      a.attempts = c.at("attempts").get<std::int64_t>();
      a.passes = c.at("passes").get<std::int64_t>();
      a.p_single_attempt = real(c, "p_single_attempt");
      a.p_ci_low = real(c, "p_ci_low");
      a.p_ci_high = real(c, "p_ci_high");
      a.p_dispersion = c.at("p_dispersion").get<double>();
      a.mean_attempts_to_pass = real(c, "mean_attempts_to_pass");
      a.attempts_to_pass_histogram = c.at("attempts_to_pass_histogram").get<std::vector<std::int64_t>>();
      for (const auto& h : c.at("hazard"))
        a.hazard.push_back({h.at("attempt").get<std::int32_t>(), h.at("at_risk").get<std::int64_t>(),
                            h.at("passes").get<std::int64_t>(), real(h, "hazard"), real(h, "ci_low"),
                            real(h, "ci_high")});
      a.life_table_particles = c.at("life_table_particles").get<std::int64_t>();
      a.constant_hazard_p_value = real(c, "constant_hazard_p_value");
      a.constant_hazard_dof = c.at("constant_hazard_dof").get<int>();
      a.geometric_law_p_value = real(c, "geometric_law_p_value");
      a.attempts_per_m = real(c, "attempts_per_m");
      // Absent from summaries written before the interval: NaN.
      if (c.contains("attempts_per_m_ci_low")) a.attempts_per_m_ci_low = real(c, "attempts_per_m_ci_low");
      if (c.contains("attempts_per_m_ci_high")) a.attempts_per_m_ci_high = real(c, "attempts_per_m_ci_high");
      a.mean_residence_time_s = real(c, "mean_residence_time_s");
      // Absent from summaries written before landings and crossings were told apart: NaN, counts 0.
      for (auto [ks, name] : {std::pair{&a.landing, std::string("landing")}, {&a.crossing, "crossing"}}) {
        if (!c.contains(name + "s")) continue;
        ks->attempts = c.at(name + "s").get<std::int64_t>();
        ks->passes = c.at(name + "_passes").get<std::int64_t>();
        ks->p = real(c, "p_" + name);
        ks->p_ci_low = real(c, "p_" + name + "_ci_low");
        ks->p_ci_high = real(c, "p_" + name + "_ci_high");
        ks->per_m = real(c, name + "s_per_m");
        ks->per_m_ci_low = real(c, name + "s_per_m_ci_low");
        ks->per_m_ci_high = real(c, name + "s_per_m_ci_high");
      }
      r.attempts.push_back(std::move(a));
    }
    r.bed = bed_from_json(j);
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(origin, "(malformed run summary)",
                           std::string("a summary written by sift study: ") + e.what());
  }
  return r;
}

std::vector<calibration::DesignData> load_data_file(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  if (ext == ".json" || ext == ".JSON") {
    nlohmann::json j;
    try {
      std::ifstream in(path, std::ios::binary);
      std::ostringstream ss;
      ss << in.rdbuf();
      j = nlohmann::json::parse(ss.str());
    } catch (const std::exception&) {
      j = nullptr;  // load_inputs says what is wrong with it
    }
    if (j.is_object() && j.contains("case_toml") && j.contains("classes") && j.contains("run_summary"))
      return {calibration::from_run(run_from_json(j, path), path)};
  }
  return calibration::load_inputs({path});
}

}  // namespace sift::workflows
