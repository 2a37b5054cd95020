// An optimisation (sift/workflows/optimize.hpp): the design by the fitted model, its case file, and the
// verification by a DEM run of it.
#include "sift/workflows/optimize.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "log_line.hpp"
#include "sift/calibration/domain.hpp"
#include "sift/calibration/optimize.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/case.hpp"
#include "sift/io/goal.hpp"
#include "sift/io/run_file.hpp"
#include "sift/process_models/partition.hpp"
#include "sift/stats/attempt_stats.hpp"
#include "sift/workflows/child.hpp"
#include "sift/workflows/run_files.hpp"
#include "sift/workflows/run_json.hpp"

namespace sift::workflows {
namespace {

namespace fs = std::filesystem;
using core::units::to_mm;
using nlohmann::json;

std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

std::string interval(double lo, double hi, const char* spec = "%.4g") {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "[" + std::string&& once inlined here.
  std::string out = "[";
  out += fmt(lo, spec);
  out += ", ";
  out += fmt(hi, spec);
  out += "]";
  return out;
}

}  // namespace

std::string target_text(const core::Goal& g) {
  if (g.target == core::GoalTarget::kD50) return "d50 = " + fmt(to_mm(g.d50), "%.6g") + " mm";
  return "largest recovery of the classes below " + fmt(to_mm(g.cut), "%.6g") + " mm with at most " +
         fmt(100 * g.max_misplaced, "%.6g") + " % of the " + fmt(to_mm(g.near_size), "%.6g") +
         " mm class misplaced to the undersize";
}

namespace {

/// The total band of the target and the domain of the optimum, appended to the prediction's text: what
/// the fit knows of its own form there (docs/models.md, "Model discrepancy", "Domain of a fit").
std::string total_and_domain_text(const core::Goal& g, const calibration::OptimizeResult& r) {
  std::string out;
  if (r.total) {
    out += g.target == core::GoalTarget::kD50
               ? "; 95 % total band (parameter + model discrepancy) " +
                     interval(to_mm(r.target_total.low), to_mm(r.target_total.high), "%.4f") + " mm"
               : "; 95 % total band (parameter + model discrepancy): recovery " +
                     interval(100 * r.target_total.low, 100 * r.target_total.high, "%.2f") +
                     " %, misplaced " +
                     interval(100 * r.misplaced_total.low, 100 * r.misplaced_total.high, "%.2f") + " %";
  } else {
    out += "; no total band (the fit has no model discrepancy: refit it)";
  }
  if (!r.domain)
    out += "\ndomain: unknown (the fit file has none: refit it)";
  else if (r.domain->status == "inside")
    out += "\ndomain: the optimum is " + calibration::describe_domain(*r.domain);
  else
    out += "\nWARNING: the optimum lies outside the fit's domain, where the model extrapolates: " +
           calibration::describe_domain(*r.domain);
  return out;
}

std::string predicted_text_parameter(const core::Goal& g, const calibration::OptimizeResult& r);

}  // namespace

std::string predicted_text(const core::Goal& g, const calibration::OptimizeResult& r) {
  return predicted_text_parameter(g, r) + total_and_domain_text(g, r);
}

namespace {

std::string predicted_text_parameter(const core::Goal& g, const calibration::OptimizeResult& r) {
  if (!r.bands.has_bands) {
    const std::string none = " (no interval: the fit has no usable covariance)";
    if (g.target == core::GoalTarget::kD50) return "d50 " + fmt(to_mm(r.target.value), "%.4f") + " mm" + none;
    return "recovery " + fmt(100 * r.target.value, "%.2f") + " %, misplaced " +
           fmt(100 * r.misplaced.value, "%.2f") + " % (limit " + fmt(100 * g.max_misplaced, "%.4g") + " %)" +
           none;
  }
  if (g.target == core::GoalTarget::kD50)
    return "d50 " + fmt(to_mm(r.target.value), "%.4f") + " mm, 95 % interval " +
           interval(to_mm(r.target.low), to_mm(r.target.high), "%.4f") + " mm";
  return "recovery " + fmt(100 * r.target.value, "%.2f") + " %, 95 % interval " +
         interval(100 * r.target.low, 100 * r.target.high, "%.2f") + " %; misplaced " +
         fmt(100 * r.misplaced.value, "%.2f") + " % " +
         interval(100 * r.misplaced.low, 100 * r.misplaced.high, "%.2f") + " (limit " +
         fmt(100 * g.max_misplaced, "%.4g") + " %)";
}

}  // namespace

std::string design_text(const core::ScreenDesign& d) {
  return "a_x " + fmt(to_mm(d.aperture_x), "%.5g") + " mm, a_y " + fmt(to_mm(d.aperture_y), "%.5g") +
         " mm, b_x " + fmt(to_mm(d.bar_x), "%.5g") + " mm, b_y " + fmt(to_mm(d.bar_y), "%.5g") +
         " mm, width " + fmt(to_mm(d.width), "%.5g") + " mm, open area " + fmt(d.open_area(), "%.4f") +
         ", a_y/a_x " + fmt(d.shape_ratio(), "%.4g");
}

namespace {

std::string default_output(const std::string& goal_path) {
  return fs::path(goal_path).stem().string() + "-design.toml";
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw core::InputError("-o", path, "a path in a writable directory");
    out << text;
    if (!out) throw core::RuntimeFailure("sift optimize: cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

std::string tail(const std::string& path, std::size_t chars) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  return s.size() > chars ? s.substr(s.size() - chars) : s;
}

/// Runs `sift simulate CASE -o RUN --quiet` as a child process (output to LOG) and waits for it.
void simulate(const std::string& exe, const std::string& case_path, const std::string& h5,
              const std::string& log, std::optional<double> end_time, std::optional<int> threads,
              bool resume) {
  std::vector<std::string> args{"simulate", case_path, "-o", h5, "--quiet"};
  if (resume) args.push_back("--resume");
  if (end_time) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", *end_time);
    args.insert(args.end(), {"--end-time", buf});
  }
  if (threads) args.insert(args.end(), {"--threads", std::to_string(*threads)});
  const pid_t pid = spawn_sift(exe, args, log, false);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw core::RuntimeFailure("sift optimize --verify: lost the sift simulate child");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw core::RuntimeFailure("sift optimize --verify: sift simulate " + case_path + " failed (" +
                               (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                                  : "signal " + std::to_string(WTERMSIG(status))) +
                               "); " + log + " ends:\n" + tail(log, 2000));
}

Verification verify(const core::Goal& g, const calibration::OptimizeResult& r, const std::string& design_path,
                    const OptimizeOptions& o) {
  const LogSink& sink = o.log;
  Verification v;
  const fs::path p(design_path);
  v.run_file = (p.parent_path() / (p.stem().string() + ".h5")).string();
  v.log = (p.parent_path() / (p.stem().string() + ".verify.log")).string();
  // A run of this very design (the same case text: a rerun of the same goal writes the same design)
  // left by a killed --verify resumes from its last checkpoint. A run of another design (the goal or the
  // fit changed, and with it the optimum) is kept as DESIGN.h5.previous, not deleted: it may be hours of
  // DEM, and it is still a run of the design its case text names.
  bool resume = false;
  if (fs::exists(v.run_file)) {
    try {
      const auto w = core::RunFileWriter::resume(v.run_file);
      resume = started_with(*w, core::load_case(design_path), v.run_file);
    } catch (const std::exception&) {  // unreadable (cut before its first checkpoint): made again
    }
    if (!resume) {
      std::error_code ec;
      fs::rename(v.run_file, v.run_file + ".previous", ec);
      if (ec)
        fs::remove(v.run_file);
      else
        detail::log_line(sink, "sift optimize --verify: %s is a run of another design: kept as %s.previous",
                         v.run_file.c_str(), v.run_file.c_str());
    }
  }
  if (resume) detail::log_line(sink, "sift optimize --verify: resuming %s", v.run_file.c_str());
  simulate(o.sift_executable, design_path, v.run_file, v.log, o.verify_end_time, o.threads, resume);
  const core::RunData run = core::read_run(v.run_file);
  v.end_time_s = run.end_time_s;
  v.steady_from_s = run.config.run.steady_from_s;
  const auto& pred = r.bands;
  for (std::size_t k = 0; k < run.passing.classes.size(); ++k) {
    const auto& c = run.passing.classes[k];
    VerifiedClass vc;
    vc.diameter = c.diameter;
    vc.predicted = pred.classes.at(k).passing;
    vc.simulated = c.fraction_passing;
    vc.simulated_ci =
        core::dispersed_wilson_interval(c.fraction_passing, core::binomial_trials(c), c.dispersion);
    vc.inside = vc.predicted.low <= vc.simulated && vc.simulated <= vc.predicted.high;
    vc.overlap = vc.simulated_ci.low <= vc.predicted.high && vc.predicted.low <= vc.simulated_ci.high;
    if (r.total) {
      vc.predicted_total = r.total->classes.at(k).passing;
      vc.inside_total = vc.predicted_total.low <= vc.simulated && vc.simulated <= vc.predicted_total.high;
    }
    v.classes.push_back(vc);
  }
  if (g.target == core::GoalTarget::kD50) {
    const auto d = run.config.feed.diameters();
    v.simulated_target = process_models::partition_size(d, run.passing.partition_to_oversize(), 0.5);
  } else {
    v.simulated_target = calibration::undersize_recovery(run.passing, run.config.feed, g.undersize_classes);
  }
  v.target_inside = r.target.low <= v.simulated_target && v.simulated_target <= r.target.high;
  v.total = r.total.has_value();
  if (v.total) {
    v.target_inside_total =
        r.target_total.low <= v.simulated_target && v.simulated_target <= r.target_total.high;
    int inside = 0;
    for (const auto& c : v.classes) inside += c.inside_total;
    detail::log_line(sink,
                     "sift optimize --verify: against the 95 %% total band (parameter + model discrepancy): "
                     "DEM target %s it, %d of %zu classes inside theirs",
                     v.target_inside_total ? "inside" : "outside", inside, v.classes.size());
  } else {
    detail::log_line(sink, "sift optimize --verify: no total band (the fit has no model discrepancy)");
  }
  return v;
}

/// An interval's end: null when the fit gave no intervals (no usable covariance).
json ci(double x, bool intervals) {
  return intervals ? number(x) : json(nullptr);
}

json target_json(const core::Goal& g, const calibration::OptimizeResult& r) {
  const bool iv = r.bands.has_bands;
  if (g.target == core::GoalTarget::kD50)
    return {{"kind", "d50"},
            {"goal_mm", to_mm(g.d50)},
            {"predicted_mm", number(to_mm(r.target.value))},
            {"ci_low_mm", ci(to_mm(r.target.low), iv)},
            {"ci_high_mm", ci(to_mm(r.target.high), iv)}};
  return {{"kind", "recovery"},
          {"cut_mm", to_mm(g.cut)},
          {"near_size_mm", to_mm(g.near_size)},
          {"max_misplaced_percent", 100 * g.max_misplaced},
          {"predicted_percent", number(100 * r.target.value)},
          {"ci_low_percent", ci(100 * r.target.low, iv)},
          {"ci_high_percent", ci(100 * r.target.high, iv)},
          {"misplaced_percent", number(100 * r.misplaced.value)},
          {"misplaced_ci_low_percent", ci(100 * r.misplaced.low, iv)},
          {"misplaced_ci_high_percent", ci(100 * r.misplaced.high, iv)}};
}

}  // namespace

json optimize_json(const OptimizeOutcome& out) {
  const core::Goal& g = out.goal;
  const calibration::CalibratedModel& m = out.model;
  const calibration::OptimizeResult& r = out.result;
  const std::string& design_path = out.design_path;
  const std::optional<Verification>& v = out.verify;
  const double total_wall_s = out.total_wall_s;
  const auto& d = r.design;
  json design = {{"name", d.name},
                 {"aperture_x_mm", to_mm(d.aperture_x)},
                 {"aperture_y_mm", to_mm(d.aperture_y)},
                 {"bar_x_mm", to_mm(d.bar_x)},
                 {"bar_y_mm", to_mm(d.bar_y)},
                 {"width_mm", to_mm(d.width)},
                 {"pitches_across", std::lround(d.width / d.pitch_x())},
                 {"open_area", d.open_area()},
                 {"shape_ratio", d.shape_ratio()},
                 {"feed_rate_kg_s", r.feed.mass_rate_kg_s},
                 {"bar_rule", g.bar_rule == core::BarRule::kProportional ? "proportional" : "kept-side"},
                 {"kept_side", g.keep_side ? json(std::string(1, g.keep_side)) : json(nullptr)}};
  json classes = json::array();
  const auto& b = r.bands;
  for (std::size_t k = 0; k < b.prediction.classes.size(); ++k) {
    const auto& c = b.prediction.classes[k];
    json cj = {{"diameter_mm", to_mm(c.diameter)},
               {"percent_passing", 100 * c.fraction_passing},
               {"percent_passing_ci_low", ci(100 * b.classes[k].passing.low, b.has_bands)},
               {"percent_passing_ci_high", ci(100 * b.classes[k].passing.high, b.has_bands)}};
    if (r.total) {
      cj["percent_passing_total_low"] = number(100 * r.total->classes[k].passing.low);
      cj["percent_passing_total_high"] = number(100 * r.total->classes[k].passing.high);
    }
    if (g.target == core::GoalTarget::kRecovery) {
      cj["undersize"] = k < g.undersize_classes;
      cj["near_size"] = k == g.near_class;
    }
    classes.push_back(std::move(cj));
  }
  const auto s =
      process_models::summarize_partition(g.base.feed.diameters(), b.prediction.partition_to_oversize());
  json j = {{"goal", g.origin},
            {"fit", m.fit_path},
            {"case", g.case_path},
            {"model", m.model.name},
            {"target", target_json(g, r)},
            {"design", design},
            {"design_file", design_path},
            {"classes", classes},
            {"intervals", b.has_bands},
            {"d50_mm", number(to_mm(s.d50))},
            {"d50_mm_ci_low", ci(to_mm(b.d50.low), b.has_bands)},
            {"d50_mm_ci_high", ci(to_mm(b.d50.high), b.has_bands)},
            {"ep_mm", number(to_mm(s.ep))},
            {"ep_mm_ci_low", ci(to_mm(b.ep.low), b.has_bands)},
            {"ep_mm_ci_high", ci(to_mm(b.ep.high), b.has_bands)},
            {"algorithm", r.algorithm},
            {"evaluations", r.evaluations},
            {"wall_s", r.wall_s},
            {"total_wall_s", total_wall_s}};
  // Keys added with the domain and the model discrepancy: where the optimum lies against the fit's
  // calibration data (null: the fit file has no domain), and the total band (total_band false: none).
  j["domain"] = r.domain ? calibration::domain_check_json(*r.domain) : json(nullptr);
  j["outside_domain"] = r.domain ? json(r.domain->status != "inside") : json(nullptr);
  j["total_band"] = r.total.has_value();
  if (r.total) {
    calibration::add_partition_total_keys(j, *r.total);
    auto& t = j["target"];
    if (g.target == core::GoalTarget::kD50) {
      t["total_low_mm"] = number(to_mm(r.target_total.low));
      t["total_high_mm"] = number(to_mm(r.target_total.high));
    } else {
      t["total_low_percent"] = number(100 * r.target_total.low);
      t["total_high_percent"] = number(100 * r.target_total.high);
      t["misplaced_total_low_percent"] = number(100 * r.misplaced_total.low);
      t["misplaced_total_high_percent"] = number(100 * r.misplaced_total.high);
    }
  }
  if (!v) {
    j["verify"] = nullptr;
    return j;
  }
  json vc = json::array();
  int inside = 0, inside_total = 0;
  for (const auto& c : v->classes) {
    inside += c.inside;
    inside_total += c.inside_total;
    vc.push_back({{"diameter_mm", to_mm(c.diameter)},
                  {"predicted_percent", 100 * c.predicted.value},
                  {"predicted_ci_low", ci(100 * c.predicted.low, b.has_bands)},
                  {"predicted_ci_high", ci(100 * c.predicted.high, b.has_bands)},
                  {"simulated_percent", 100 * c.simulated},
                  {"simulated_ci_low", number(100 * c.simulated_ci.low)},
                  {"simulated_ci_high", number(100 * c.simulated_ci.high)},
                  {"inside", c.inside},
                  {"intervals_overlap", c.overlap}});
    if (v->total) {
      vc.back()["predicted_total_low"] = number(100 * c.predicted_total.low);
      vc.back()["predicted_total_high"] = number(100 * c.predicted_total.high);
      vc.back()["inside_total"] = c.inside_total;
    }
  }
  json vj = {{"run_file", v->run_file},
             {"log", v->log},
             {"end_time_s", v->end_time_s},
             {"steady_from_s", v->steady_from_s},
             {"classes", vc},
             {"inside_count", inside},
             {"class_count", v->classes.size()},
             {"target_inside", v->target_inside}};
  vj["total_band"] = v->total;
  if (v->total) {
    vj["inside_total_count"] = inside_total;
    vj["target_inside_total"] = v->target_inside_total;
  }
  if (g.target == core::GoalTarget::kD50)
    vj["simulated_d50_mm"] = number(to_mm(v->simulated_target));
  else
    vj["simulated_recovery_percent"] = number(100 * v->simulated_target);
  j["verify"] = vj;
  return j;
}

OptimizeOutcome run_optimize(const OptimizeOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const core::Goal g = core::load_goal(o.goal_path);
  if (o.threads && (*o.threads < 1 || *o.threads > 1024))
    throw core::InputError("--threads", std::to_string(*o.threads), "[1, 1024]");
  if (o.verify_end_time) {
    const double lo = g.base.run.steady_from_s;
    if (!(*o.verify_end_time > lo && *o.verify_end_time <= 1e6))
      throw core::InputError("--verify-end-time", fmt(*o.verify_end_time, "%.10g"),
                             "(" + fmt(lo, "%.10g") + ", 1e6] s: after the case's run.steady_from_s");
    if (!o.verify)
      throw core::InputError("--verify-end-time", fmt(*o.verify_end_time, "%.10g"), "only with --verify");
  }
  calibration::CalibratedModel m;
  try {
    m = calibration::load_calibrated_model(g.fit_path);
  } catch (const core::InputError& e) {
    throw core::InputError("goal.fit (" + g.fit_path + ")", e.what(), "a fit file written by sift fit");
  }
  const auto r = calibration::optimize_design(g, m);
  const std::string design_path = o.output.empty() ? default_output(o.goal_path) : o.output;

  std::string comment = "Written by sift optimize from the goal " + g.origin + ": " + target_text(g) + ".\n";
  comment +=
      "Model " + m.model.name + " fitted in " + m.fit_path + "; predicted " + predicted_text(g, r) + ".\n";
  comment += "Design: " + design_text(r.design) + " (bar rule " +
             (g.bar_rule == core::BarRule::kProportional ? "proportional" : "kept-side") + ").\n";
  comment += "Everything else is the case " + g.case_path + "; each replaced line says what it was.\n";
  const std::optional<double> rate = g.feed_rate == core::FeedRateRule::kPerWidth
                                         ? std::optional<double>(r.feed.mass_rate_kg_s)
                                         : std::nullopt;
  write_atomically(design_path, core::case_text_with_design(g.base.source_text, r.design, rate, comment));

  std::optional<Verification> v;
  if (o.verify) v = verify(g, r, design_path, o);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {g, m, r, design_path, v, total};
}

}  // namespace sift::workflows
