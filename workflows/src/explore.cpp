// An exploration (sift/workflows/explore.hpp): rounds of fit, rank and one DEM run, recorded as they happen.
#include "sift/workflows/explore.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "log_line.hpp"
#include "sift/calibration/bands.hpp"
#include "sift/calibration/data_set.hpp"
#include "sift/calibration/discrepancy.hpp"
#include "sift/calibration/domain.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/core/cpu.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/case.hpp"
#include "sift/io/explore.hpp"
#include "sift/io/run_file.hpp"
#include "sift/process_models/registry.hpp"
#include "sift/workflows/child.hpp"
#include "sift/workflows/run_json.hpp"

namespace sift::workflows {
namespace {

namespace fs = std::filesystem;
using core::units::to_mm;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return x > 0 ? "inf" : "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    out << text;
    if (!out) throw core::RuntimeFailure("sift explore: cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

// --- data ---

bool same_length(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

/// A candidate already has data when a data set with passings has its apertures, bars and deck length.
bool has_data(const core::ScreenDesign& c, const std::vector<calibration::DesignData>& data) {
  for (const auto& d : data) {
    if (d.observed.classes.empty()) continue;
    const auto& g = d.design;
    if (same_length(g.aperture_x, c.aperture_x) && same_length(g.aperture_y, c.aperture_y) &&
        same_length(g.bar_x, c.bar_x) && same_length(g.bar_y, c.bar_y) && same_length(g.length, c.length))
      return true;
  }
  return false;
}

/// Distance in (ln a_x, ln a_y) to the nearest design with passings (infinite without any).
double distance_to_data(const core::ScreenDesign& c, const std::vector<calibration::DesignData>& data) {
  double best = kInf;
  for (const auto& d : data) {
    if (d.observed.classes.empty()) continue;
    const double dx = std::log(c.aperture_x / d.design.aperture_x);
    const double dy = std::log(c.aperture_y / d.design.aperture_y);
    best = std::min(best, std::hypot(dx, dy));
  }
  return best;
}

// --- one round's fit and ranking ---

struct CandidateRank {
  /// Widest 95 % interval of % passing over the classes, of the band the exploration ranks on: the total
  /// band (parameter + model discrepancy, calibration/discrepancy.hpp) where the fit has a discrepancy,
  /// the parameter band otherwise; inf: no interval.
  double width_pp = kInf;
  double parameter_width_pp = kInf;  // the same of the parameter band alone
  double class_mm = NAN;             // the class it is at
  double low_pct = NAN, high_pct = NAN, value_pct = NAN;
  bool simulated = false;
  double distance = kInf;
};

struct Evaluation {
  std::optional<calibration::FitResult> fit;
  std::string fit_error;
  std::vector<CandidateRank> ranks;
  double widest_pp = 0;
  std::size_t widest = 0;  // the candidate it is at
  // The same over the candidates without data: what the target is judged on (a design the DEM has
  // answered is known from its run, and the same run is never repeated).
  double open_widest_pp = -1;
  std::optional<std::size_t> open_widest;
  /// "total" where the fit has a model discrepancy (three or more designs left out in turn), else
  /// "parameter": which band the widths rank and stop on.
  std::string band = "parameter";
};

/// The widest class interval of a set of bands (width, class index); inf where an end is not finite.
std::pair<double, std::size_t> widest_class(const calibration::PredictionBands& b) {
  double width = kInf;
  std::size_t at = 0;
  for (std::size_t i = 0; i < b.classes.size(); ++i) {
    const auto& p = b.classes[i].passing;
    const double w = std::isfinite(p.low) && std::isfinite(p.high) ? 100.0 * (p.high - p.low) : kInf;
    if (i == 0 || w > width) {
      width = w;
      at = i;
    }
  }
  return {width, at};
}

Evaluation evaluate(const core::ExploreSpace& s, const process_models::ModelEntry& model,
                    const std::vector<calibration::DesignData>& data) {
  Evaluation ev;
  calibration::FitOptions fo;
  // The leave-one-design-out folds teach the fit its model discrepancy, which the total band ranks on
  // (local polishes from the joint optimum: a fraction of the global fit's cost per design).
  fo.leave_one_out = true;
  try {
    if (data.empty()) throw core::InputError("data", "(none)", "at least one data set to fit");
    ev.fit = calibration::fit_model(model, data, fo);
  } catch (const core::InputError& e) {  // too few data for the model: no interval yet
    ev.fit_error = e.what();
  }
  calibration::ParameterCovariance cov;
  std::vector<double> theta = model.defaults();
  if (ev.fit) {
    theta.clear();
    for (const auto& p : ev.fit->parameters) theta.push_back(p.value);
    cov.working = ev.fit->working_covariance;
    cov.t = calibration::t_multiplier(ev.fit->confidence, ev.fit->dof);
  }
  ev.widest_pp = -1;
  for (std::size_t k = 0; k < s.candidates.size(); ++k) {
    const auto& c = s.candidates[k];
    CandidateRank r;
    r.simulated = has_data(c.design, data);
    r.distance = distance_to_data(c.design, data);
    if (ev.fit) {
      const auto b =
          calibration::predict_with_bands(model, theta, cov, c.design, c.feed, s.base.run.segments);
      if (b.has_bands) r.parameter_width_pp = widest_class(b).first;
      // The total band where the fit has a discrepancy: a candidate far from the data then ranks wide
      // however well the data pin the parameters.
      std::optional<calibration::PredictionBands> total;
      if (ev.fit->discrepancy.available() && !ev.fit->domain.empty()) {
        const auto dom =
            calibration::check_domain(ev.fit->domain, model, theta, c.design, c.feed, s.base.run.segments);
        total = calibration::total_bands(b, ev.fit->discrepancy, dom.distance_spans);
        if (!total->has_bands) total.reset();
      }
      if (total) ev.band = "total";
      const auto& used = total ? *total : b;
      if (used.has_bands) {
        const auto [w, i] = widest_class(used);
        const auto& p = used.classes[i].passing;
        r.width_pp = w;
        r.class_mm = to_mm(used.prediction.classes[i].diameter);
        r.low_pct = 100.0 * p.low;
        r.high_pct = 100.0 * p.high;
        r.value_pct = 100.0 * p.value;
      }
    }
    if (r.width_pp > ev.widest_pp) {
      ev.widest_pp = r.width_pp;
      ev.widest = k;
    }
    if (!r.simulated && r.width_pp > ev.open_widest_pp) {
      ev.open_widest_pp = r.width_pp;
      ev.open_widest = k;
    }
    ev.ranks.push_back(r);
  }
  return ev;
}

/// The candidate to run: the widest interval among those without data; ties (within 1e-9 pp, or no
/// interval at all) go to the one farthest from every design with data, then to the first in the file.
std::optional<std::size_t> choose(const Evaluation& ev) {
  std::optional<std::size_t> best;
  for (std::size_t k = 0; k < ev.ranks.size(); ++k) {
    const auto& r = ev.ranks[k];
    if (r.simulated) continue;
    if (!best) {
      best = k;
      continue;
    }
    const auto& b = ev.ranks[*best];
    const bool tie =
        (std::isinf(r.width_pp) && std::isinf(b.width_pp)) || std::abs(r.width_pp - b.width_pp) <= 1e-9;
    if ((!tie && r.width_pp > b.width_pp) || (tie && r.distance > b.distance)) best = k;
  }
  return best;
}

// --- JSON of a round ---

json fit_json(const Evaluation& ev, std::size_t designs) {
  if (!ev.fit) return nullptr;
  const auto& f = *ev.fit;
  json params = json::array();  // in the model's order
  for (const auto& p : f.parameters)
    params.push_back({{"name", p.descriptor.name},
                      {"value", p.value},
                      {"std_error", number(p.std_error)},
                      {"ci_low", number(p.ci_low)},
                      {"ci_high", number(p.ci_high)},
                      {"unit", p.descriptor.unit}});
  return {{"model", f.model},
          {"parameters", params},
          {"identifiable", f.identifiable},
          {"confidence", f.confidence},
          {"dof", f.dof},
          {"n_points", f.n_points},
          {"designs", designs},
          {"r2", number(f.r2)},
          {"rmse_percentage_points", number(100 * f.rmse)},
          {"discrepancy",
           f.discrepancy.available() ? calibration::discrepancy_to_json(f.discrepancy) : json(nullptr)}};
}

json design_json(const core::ExploreCandidate& c) {
  return {{"name", c.name},
          {"aperture_x_mm", to_mm(c.design.aperture_x)},
          {"aperture_y_mm", to_mm(c.design.aperture_y)},
          {"bar_x_mm", to_mm(c.design.bar_x)},
          {"bar_y_mm", to_mm(c.design.bar_y)},
          {"width_mm", to_mm(c.design.width)},
          {"feed_rate_kg_s", c.feed.mass_rate_kg_s}};
}

json ranks_json(const core::ExploreSpace& s, const Evaluation& ev) {
  json list = json::array();
  for (std::size_t k = 0; k < s.candidates.size(); ++k) {
    const auto& r = ev.ranks[k];
    json j = design_json(s.candidates[k]);
    j["widest_interval_pp"] = number(r.width_pp);  // null: no interval (no usable fit)
    j["widest_class_mm"] = number(r.class_mm);
    j["percent_passing"] = number(r.value_pct);
    j["percent_passing_ci_low"] = number(r.low_pct);
    j["percent_passing_ci_high"] = number(r.high_pct);
    // Key added with the total band: the widest interval of the parameter band alone (the interval keys
    // above are of the band the round ranks on, its "band").
    j["parameter_interval_pp"] = number(r.parameter_width_pp);
    j["has_data"] = r.simulated;
    list.push_back(std::move(j));
  }
  return list;
}

/// What identifies the space (a rerun must match it to continue): all but the budget, the target and the
/// data files (new data, a larger budget or a tighter target continue an exploration).
json identity_json(const core::ExploreSpace& s) {
  json cands = json::array();
  for (const auto& c : s.candidates) cands.push_back(design_json(c));
  // The case by its text, not its path: a folder moved to another machine, or a command run from another
  // folder, is the same exploration.
  return {{"model", s.model}, {"criterion", s.criterion}, {"case_toml", s.case_text}, {"candidates", cands}};
}

// --- DEM runs ---

struct RunPaths {
  std::string name, case_file, h5, log, summary;
};

RunPaths run_paths(const std::string& dir, int round, const std::string& candidate) {
  char b[32];
  std::snprintf(b, sizeof b, "r%02d-", round);
  RunPaths p;
  p.name = b + candidate;
  p.case_file = dir + "/cases/" + p.name + ".toml";
  p.h5 = dir + "/runs/" + p.name + ".h5";
  p.log = dir + "/runs/" + p.name + ".log";
  p.summary = dir + "/summaries/" + p.name + ".json";
  return p;
}

/// The summary of this very run (same case text), when one is there and whole.
std::optional<json> load_summary(const RunPaths& p, const std::string& case_text, const LogSink& sink) {
  if (!fs::exists(p.summary)) return std::nullopt;
  try {
    json j = json::parse(read_text(p.summary));
    if (j.value("case_toml", std::string()) == case_text) return j;
    detail::log_line(sink, "sift explore: %s: summary of another case text; made again", p.name.c_str());
  } catch (const std::exception&) {  // half-written by a kill
  }
  return std::nullopt;
}

json write_summary(const RunPaths& p) {
  json j = run_json(core::read_run(p.h5));
  j["run_file"] = fs::path(p.h5).filename().string();
  write_atomic(p.summary, j.dump(2) + "\n");
  return j;
}

bool finished(const RunPaths& p, const core::Case& c) {
  if (!fs::exists(p.h5) || fs::exists(p.h5 + ".partial")) return false;
  try {
    // The last checkpoint at the end time, or the stop rule ended the run earlier (run.stop_when_ci_pp).
    return core::run_finished(p.h5, c.run.end_time_s, c.run.time_step_s);
  } catch (const std::exception&) {
    return false;
  }
}

double done_time(const std::string& h5) {
  if (!fs::exists(h5)) return 0.0;
  try {
    return core::last_checkpoint_time(h5);
  } catch (const std::exception&) {
    return 0.0;
  }
}

pid_t spawn_simulate(const std::string& exe, const RunPaths& p, int threads, bool resume) {
  std::vector<std::string> args{"simulate", p.case_file, "-o", p.h5, "--threads", std::to_string(threads),
                                "--quiet"};
  if (resume) args.push_back("--resume");
  return spawn_sift(exe, args, p.log);
}

/// Makes sure round `round`'s run is done and summarised; returns its summary and the wall time spent
/// in this session (0 when it was finished before).
std::pair<json, double> ensure_run(const RunPaths& p, const core::ExploreCandidate& cand, int threads,
                                   const ExploreOptions& o) {
  const double poll_s = o.poll_s;
  const LogSink& sink = o.log;
  if (!fs::exists(p.case_file) || read_text(p.case_file) != cand.case_text)
    write_atomic(p.case_file, cand.case_text);
  if (auto j = load_summary(p, cand.case_text, sink)) return {*j, 0.0};
  const core::Case c = core::parse_case(cand.case_text, p.case_file);
  if (finished(p, c)) return {write_summary(p), 0.0};
  const bool resume = fs::exists(p.h5);
  if (!resume) fs::remove(p.h5 + ".partial");  // a partial never published holds nothing to resume
  const double t0 = done_time(p.h5);
  detail::log_line(sink, "sift explore: %s %s (t = %.3g of %.3g s, %d thread%s; log %s)",
                   resume ? "resuming" : "starting", p.name.c_str(), t0, c.run.end_time_s, threads,
                   threads == 1 ? "" : "s", p.log.c_str());
  const pid_t pid = spawn_simulate(o.sift_executable, p, threads, resume);
  const auto start = Clock::now();
  auto last = start;
  int status = 0;
  while (true) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0) throw core::RuntimeFailure("sift explore: lost the sift simulate child of " + p.name);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last).count() >= poll_s) {
      last = now;
      detail::log_line(sink, "sift explore: %s at %.3g of %.3g s (%.0f s wall)", p.name.c_str(),
                       done_time(p.h5), c.run.end_time_s, std::chrono::duration<double>(now - start).count());
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0))
    throw core::RuntimeFailure("sift explore: the run " + p.name + " failed (exit " +
                               std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "); see " +
                               p.log + "; the same command resumes it");
  detail::log_line(sink, "sift explore: %s done in %.1f s", p.name.c_str(), wall);
  return {write_summary(p), wall};
}

// --- the exploration ---

}  // namespace

json run_explore(const ExploreOptions& o) {
  const LogSink& sink = o.log;
  const core::ExploreSpace s = core::load_space(o.space_path);
  process_models::ModelEntry model;
  try {
    model = process_models::find_model(s.model);
  } catch (const core::InputError& e) {
    throw core::InputError("explore.model", "\"" + s.model + "\"", e.allowed());
  }
  if (o.threads < 0 || o.threads > 1024)
    throw core::InputError("--threads", std::to_string(o.threads), "[0, 1024]");
  if (!(o.poll_s > 0)) throw core::InputError("--progress-every", fmt(o.poll_s), "a number of seconds > 0");
  std::error_code ec;
  for (const char* sub : {"/cases", "/runs", "/summaries"}) fs::create_directories(o.dir + sub, ec);
  if (ec) throw core::InputError("-o", o.dir, "a folder that can be created and written");
  const int threads = o.threads > 0 ? o.threads : core::default_threads();

  std::vector<calibration::DesignData> data;
  for (const auto& f : s.data) {
    auto part = load_data_file(f);
    data.insert(data.end(), part.begin(), part.end());
  }

  const std::string rounds_path = o.dir + "/rounds.json";
  const json identity = identity_json(s);
  json rounds = json::array();
  if (fs::exists(rounds_path)) {
    json old;
    try {
      old = json::parse(read_text(rounds_path));
    } catch (const std::exception& e) {
      throw core::InputError("-o", o.dir, std::string("a folder whose rounds.json reads (") + e.what() + ")");
    }
    if (!old.is_object() || old.value("explore", json()) != identity)
      throw core::InputError(
          "-o", o.dir,
          "a new folder, or one holding an exploration of this same space (model, criterion, "
          "case text with its overrides, candidates; only budget_runs, target_width_pp and the "
          "data may change)");
    rounds = old.value("rounds", json::array());
  }
  json data_files = json::array();
  for (const auto& f : s.data) data_files.push_back(f);
  auto document = [&] {
    json doc = {{"space", o.space_path},
                {"case", s.case_path},
                {"explore", identity},
                {"budget_runs", s.budget_runs},
                {"target_width_pp", s.target_width_pp},
                {"data_files", data_files},
                {"rounds", rounds}};
    const bool stopped = !rounds.empty() && rounds.back().contains("stop");
    doc["stop_reason"] = stopped ? rounds.back()["stop_reason"] : json(nullptr);
    int runs = 0;
    for (const auto& r : rounds) runs += r.contains("chosen") && !r["chosen"].is_null() ? 1 : 0;
    doc["runs"] = runs;
    doc["final_fit"] = rounds.empty() ? json(nullptr) : rounds.back()["fit"];
    return doc;
  };
  auto save = [&] { write_atomic(rounds_path, document().dump(2) + "\n"); };

  // A stop decided under another budget, target or data is decided again.
  if (!rounds.empty() && rounds.back().contains("stop")) {
    const auto& st = rounds.back();
    if (st.value("budget_runs", -1) == s.budget_runs &&
        st.value("target_width_pp", -1.0) == s.target_width_pp &&
        st.value("data_files", json()) == data_files) {
      detail::log_line(sink, "sift explore: %s finished before (%s)", o.dir.c_str(),
                       st["stop_reason"].get<std::string>().c_str());
    } else {
      rounds.erase(rounds.size() - 1);
    }
  }

  auto candidate_index = [&](const std::string& name) {
    for (std::size_t k = 0; k < s.candidates.size(); ++k)
      if (s.candidates[k].name == name) return k;
    throw core::RuntimeFailure("sift explore: rounds.json names an unknown candidate " + name);
  };
  auto add_run = [&](json& round) {
    const std::size_t k = candidate_index(round["chosen"]["name"].get<std::string>());
    const RunPaths p = run_paths(o.dir, round["round"].get<int>(), s.candidates[k].name);
    const int t = round["run"].value("threads", threads);  // a resumed run keeps its thread count
    auto [summary, wall] = ensure_run(p, s.candidates[k], t, o);
    data.push_back(calibration::from_run(run_from_json(summary, p.summary), p.summary));
    if (round["run"].value("status", "") != "done" || wall > 0) {
      round["run"]["status"] = "done";
      round["run"]["wall_s"] = round["run"].value("wall_s", 0.0) + wall;
      save();
    }
  };

  // Rounds recorded before: their runs finished (or resumed), their data added.
  for (auto& r : rounds)
    if (!r.contains("stop")) add_run(r);

  while (rounds.empty() || !rounds.back().contains("stop")) {
    const int n = static_cast<int>(rounds.size()) + 1;
    const int runs_done = static_cast<int>(rounds.size());
    const Evaluation ev = evaluate(s, model, data);
    json round = {{"round", n},
                  {"data_designs", static_cast<int>(data.size())},
                  {"fit", fit_json(ev, data.size())},
                  {"candidates", ranks_json(s, ev)},
                  {"widest_interval_pp", number(ev.widest_pp)},
                  {"widest_candidate", s.candidates[ev.widest].name},
                  {"widest_without_data_pp", ev.open_widest ? number(ev.open_widest_pp) : json(nullptr)},
                  {"widest_without_data_candidate",
                   ev.open_widest ? json(s.candidates[*ev.open_widest].name) : json(nullptr)}};
    if (!ev.fit) round["fit_error"] = ev.fit_error;
    // Key added with the total band: which band the interval widths of this round are of.
    round["band"] = ev.band;
    const std::string interval = "95 % " + ev.band + "-band interval";
    std::string stop, reason;
    const auto pick = choose(ev);
    if (ev.open_widest && std::isfinite(ev.open_widest_pp) && ev.open_widest_pp < s.target_width_pp) {
      stop = "target";
      reason = "target reached: the widest " + interval + " among the candidates without data is " +
               fmt(ev.open_widest_pp, "%.3g") + " pp (at " + s.candidates[*ev.open_widest].name +
               "), below " + fmt(s.target_width_pp) + " pp";
    } else if (runs_done >= s.budget_runs) {
      stop = "budget";
      reason = "budget spent: " + std::to_string(runs_done) + " of " + std::to_string(s.budget_runs) +
               " runs done; the widest " + interval + " is " +
               (std::isfinite(ev.widest_pp) ? fmt(ev.widest_pp, "%.3g") + " pp" : std::string("unbounded")) +
               " (at " + s.candidates[ev.widest].name + "), target " + fmt(s.target_width_pp) + " pp";
    } else if (!pick) {
      stop = "exhausted";
      reason = "every candidate has data; the widest " + interval + " is " +
               (std::isfinite(ev.widest_pp) ? fmt(ev.widest_pp, "%.3g") + " pp" : std::string("unbounded"));
    }
    if (!stop.empty()) {
      round["chosen"] = nullptr;
      round["stop"] = stop;
      round["stop_reason"] = reason;
      round["budget_runs"] = s.budget_runs;
      round["target_width_pp"] = s.target_width_pp;
      round["data_files"] = data_files;
      rounds.push_back(round);
      save();
      detail::log_line(sink, "sift explore: round %d: %s", n, reason.c_str());
      break;
    }
    const auto& cand = s.candidates[*pick];
    const auto& rank = ev.ranks[*pick];
    const RunPaths p = run_paths(o.dir, n, cand.name);
    json chosen = design_json(cand);
    chosen["widest_interval_pp"] = number(rank.width_pp);
    chosen["why"] = std::isfinite(rank.width_pp)
                        ? "the widest " + ev.band + "-band interval among the candidates without data"
                        : std::string("no interval (no usable fit): the farthest from the data");
    chosen["case"] = fs::relative(p.case_file, o.dir).string();
    chosen["run"] = fs::relative(p.h5, o.dir).string();
    chosen["log"] = fs::relative(p.log, o.dir).string();
    chosen["summary"] = fs::relative(p.summary, o.dir).string();
    round["chosen"] = chosen;
    round["run"] = {{"status", "running"}, {"threads", threads}, {"wall_s", 0.0}};
    detail::log_line(sink, "sift explore: round %d: widest %s %s pp at %s; running %s (%s pp)", n,
                     interval.c_str(), fmt(ev.widest_pp, "%.3g").c_str(),
                     s.candidates[ev.widest].name.c_str(), cand.name.c_str(),
                     fmt(rank.width_pp, "%.3g").c_str());
    write_atomic(p.case_file, cand.case_text);
    rounds.push_back(round);
    save();
    add_run(rounds.back());
  }

  return document();
}

}  // namespace sift::workflows
