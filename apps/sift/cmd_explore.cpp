// sift explore SPACE.toml -o DIR [--json]: active learning over a design space. Each round fits the
// space's model to every data set so far, predicts every candidate design with its 95 % bands, and runs
// the DEM (a `sift simulate` child, as `sift study` runs them) at the candidate whose band of % passing is
// the widest over its classes, until that width is below the target or the budget of runs is spent.
// DIR/rounds.json records every round as it happens, so that the same command continues a killed
// exploration: rounds done are not redone, a half-done run resumes (`--resume`), a finished one is read.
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

#include "child.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "sift/calibration/bands.hpp"
#include "sift/calibration/data_set.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/core/cpu.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/case.hpp"
#include "sift/io/explore.hpp"
#include "sift/io/run_file.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::app {
namespace {

namespace fs = std::filesystem;
using core::units::to_mm;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct ExploreOptions {
  std::string space_path, dir;
  bool json = false;
  int threads = 0;     // 0: one per idle core
  double poll_s = 30;  // progress line interval during a run
};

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
  double width_pp = kInf;  // widest 95 % interval of % passing over the classes; inf: no interval
  double class_mm = NAN;   // the class it is at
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
};

Evaluation evaluate(const core::ExploreSpace& s, const process_models::ModelEntry& model,
                    const std::vector<calibration::DesignData>& data) {
  Evaluation ev;
  calibration::FitOptions fo;
  fo.leave_one_out = false;  // not needed to rank; the final fit is refitted by `sift fit` if wanted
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
      if (b.has_bands) {
        r.width_pp = 0;
        for (std::size_t i = 0; i < b.classes.size(); ++i) {
          const auto& p = b.classes[i].passing;
          const double w = std::isfinite(p.low) && std::isfinite(p.high) ? 100.0 * (p.high - p.low) : kInf;
          if (i == 0 || w > r.width_pp) {
            r.width_pp = w;
            r.class_mm = to_mm(b.prediction.classes[i].diameter);
            r.low_pct = 100.0 * p.low;
            r.high_pct = 100.0 * p.high;
            r.value_pct = 100.0 * p.value;
          }
        }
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
  return {
      {"model", f.model},           {"parameters", params}, {"identifiable", f.identifiable},
      {"confidence", f.confidence}, {"dof", f.dof},         {"n_points", f.n_points},
      {"designs", designs},         {"r2", number(f.r2)},   {"rmse_percentage_points", number(100 * f.rmse)}};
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
std::optional<json> load_summary(const RunPaths& p, const std::string& case_text) {
  if (!fs::exists(p.summary)) return std::nullopt;
  try {
    json j = json::parse(read_text(p.summary));
    if (j.value("case_toml", std::string()) == case_text) return j;
    std::fprintf(stderr, "sift explore: %s: summary of another case text; made again\n", p.name.c_str());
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
    return core::last_checkpoint_time(p.h5) >= c.run.end_time_s - 1.5 * c.run.time_step_s;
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

pid_t spawn_simulate(const RunPaths& p, int threads, bool resume) {
  std::vector<std::string> args{"simulate", p.case_file, "-o", p.h5, "--threads", std::to_string(threads),
                                "--quiet"};
  if (resume) args.push_back("--resume");
  return spawn_sift(args, p.log);
}

/// Makes sure round `round`'s run is done and summarised; returns its summary and the wall time spent
/// in this session (0 when it was finished before).
std::pair<json, double> ensure_run(const RunPaths& p, const core::ExploreCandidate& cand, int threads,
                                   double poll_s) {
  if (!fs::exists(p.case_file) || read_text(p.case_file) != cand.case_text)
    write_atomic(p.case_file, cand.case_text);
  if (auto j = load_summary(p, cand.case_text)) return {*j, 0.0};
  const core::Case c = core::parse_case(cand.case_text, p.case_file);
  if (finished(p, c)) return {write_summary(p), 0.0};
  const bool resume = fs::exists(p.h5);
  if (!resume) fs::remove(p.h5 + ".partial");  // a partial never published holds nothing to resume
  const double t0 = done_time(p.h5);
  std::fprintf(stderr, "sift explore: %s %s (t = %.3g of %.3g s, %d thread%s; log %s)\n",
               resume ? "resuming" : "starting", p.name.c_str(), t0, c.run.end_time_s, threads,
               threads == 1 ? "" : "s", p.log.c_str());
  const pid_t pid = spawn_simulate(p, threads, resume);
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
      std::fprintf(stderr, "sift explore: %s at %.3g of %.3g s (%.0f s wall)\n", p.name.c_str(),
                   done_time(p.h5), c.run.end_time_s, std::chrono::duration<double>(now - start).count());
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0))
    throw core::RuntimeFailure("sift explore: the run " + p.name + " failed (exit " +
                               std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "); see " +
                               p.log + "; the same command resumes it");
  std::fprintf(stderr, "sift explore: %s done in %.1f s\n", p.name.c_str(), wall);
  return {write_summary(p), wall};
}

// --- output ---

std::string params_text(const json& fit) {
  if (fit.is_null()) return "(no fit)";
  std::string out;
  for (const auto& p : fit["parameters"]) {
    auto v = [](const json& x) { return x.is_number() ? x.get<double>() : NAN; };
    out += (out.empty() ? "" : ", ") + p["name"].get<std::string>() + " " + fmt(v(p["value"])) + " [" +
           fmt(v(p["ci_low"])) + ", " + fmt(v(p["ci_high"])) + "]";
  }
  return out;
}

void print_table(const json& doc) {
  const auto& e = doc["explore"];
  std::printf("sift explore: %s; model %s, %zu candidates, budget %d runs, target %s pp\n",
              doc["space"].get<std::string>().c_str(), e["model"].get<std::string>().c_str(),
              e["candidates"].size(), doc["budget_runs"].get<int>(),
              fmt(doc["target_width_pp"].get<double>()).c_str());
  std::printf("%5s %5s  %-24s  %-34s  %s\n", "round", "data", "widest 95% interval", "decision",
              "fit (95% intervals)");
  for (const auto& r : doc["rounds"]) {
    const std::string widest = r["widest_interval_pp"].is_number()
                                   ? fmt(r["widest_interval_pp"].get<double>(), "%.3g") + " pp at " +
                                         r["widest_candidate"].get<std::string>()
                                   : "none (no usable fit)";
    std::string decision;
    if (r.contains("stop")) {
      decision = "stop: " + r["stop"].get<std::string>();
    } else {
      const auto& c = r["chosen"];
      decision = "run " + c["name"].get<std::string>() + " (" + fmt(c["aperture_x_mm"].get<double>()) +
                 " x " + fmt(c["aperture_y_mm"].get<double>()) + " mm)";
      if (r["run"].value("status", "") != "done") decision += " [unfinished]";
    }
    std::printf("%5d %5d  %-24s  %-34s  %s\n", r["round"].get<int>(), r["data_designs"].get<int>(),
                widest.c_str(), decision.c_str(), params_text(r["fit"]).c_str());
  }
  if (doc["rounds"].empty()) return;
  const auto& last = doc["rounds"].back();
  std::printf("\ncandidates at round %d:\n", last["round"].get<int>());
  std::printf("%6s %8s %8s %8s %8s %9s %11s %9s %20s %5s\n", "name", "a_x_mm", "a_y_mm", "b_x_mm", "b_y_mm",
              "width_mm", "widest_pp", "class_mm", "% passing [95%]", "data");
  auto v = [](const json& x) { return x.is_number() ? x.get<double>() : NAN; };
  for (const auto& c : last["candidates"]) {
    const std::string band = fmt(v(c["percent_passing"]), "%.2f") + " [" +
                             fmt(v(c["percent_passing_ci_low"]), "%.2f") + ", " +
                             fmt(v(c["percent_passing_ci_high"]), "%.2f") + "]";
    std::printf(
        "%6s %8s %8s %8s %8s %9s %11s %9s %20s %5s\n", c["name"].get<std::string>().c_str(),
        fmt(v(c["aperture_x_mm"])).c_str(), fmt(v(c["aperture_y_mm"])).c_str(), fmt(v(c["bar_x_mm"])).c_str(),
        fmt(v(c["bar_y_mm"])).c_str(), fmt(v(c["width_mm"])).c_str(),
        c["widest_interval_pp"].is_number() ? fmt(v(c["widest_interval_pp"]), "%.3g").c_str() : "none",
        fmt(v(c["widest_class_mm"])).c_str(), band.c_str(), c["has_data"].get<bool>() ? "yes" : "no");
  }
  if (doc.contains("stop_reason") && doc["stop_reason"].is_string())
    std::printf("\nstopped: %s\n", doc["stop_reason"].get<std::string>().c_str());
  std::printf("final fit: %s\n", params_text(doc["final_fit"]).c_str());
}

// --- the exploration ---

void run_explore(const ExploreOptions& o) {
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
      std::fprintf(stderr, "sift explore: %s finished before (%s)\n", o.dir.c_str(),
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
    auto [summary, wall] = ensure_run(p, s.candidates[k], t, o.poll_s);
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
    std::string stop, reason;
    const auto pick = choose(ev);
    if (ev.open_widest && std::isfinite(ev.open_widest_pp) && ev.open_widest_pp < s.target_width_pp) {
      stop = "target";
      reason = "target reached: the widest 95 % interval among the candidates without data is " +
               fmt(ev.open_widest_pp, "%.3g") + " pp (at " + s.candidates[*ev.open_widest].name +
               "), below " + fmt(s.target_width_pp) + " pp";
    } else if (runs_done >= s.budget_runs) {
      stop = "budget";
      reason = "budget spent: " + std::to_string(runs_done) + " of " + std::to_string(s.budget_runs) +
               " runs done; the widest 95 % interval is " +
               (std::isfinite(ev.widest_pp) ? fmt(ev.widest_pp, "%.3g") + " pp" : std::string("unbounded")) +
               " (at " + s.candidates[ev.widest].name + "), target " + fmt(s.target_width_pp) + " pp";
    } else if (!pick) {
      stop = "exhausted";
      reason = "every candidate has data; the widest 95 % interval is " +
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
      std::fprintf(stderr, "sift explore: round %d: %s\n", n, reason.c_str());
      break;
    }
    const auto& cand = s.candidates[*pick];
    const auto& rank = ev.ranks[*pick];
    const RunPaths p = run_paths(o.dir, n, cand.name);
    json chosen = design_json(cand);
    chosen["widest_interval_pp"] = number(rank.width_pp);
    chosen["why"] = std::isfinite(rank.width_pp) ? "the widest interval among the candidates without data"
                                                 : "no interval (no usable fit): the farthest from the data";
    chosen["case"] = fs::relative(p.case_file, o.dir).string();
    chosen["run"] = fs::relative(p.h5, o.dir).string();
    chosen["log"] = fs::relative(p.log, o.dir).string();
    chosen["summary"] = fs::relative(p.summary, o.dir).string();
    round["chosen"] = chosen;
    round["run"] = {{"status", "running"}, {"threads", threads}, {"wall_s", 0.0}};
    std::fprintf(stderr, "sift explore: round %d: widest interval %s pp at %s; running %s (%s pp)\n", n,
                 fmt(ev.widest_pp, "%.3g").c_str(), s.candidates[ev.widest].name.c_str(), cand.name.c_str(),
                 fmt(rank.width_pp, "%.3g").c_str());
    write_atomic(p.case_file, cand.case_text);
    rounds.push_back(round);
    save();
    add_run(rounds.back());
  }

  const json doc = document();
  if (o.json)
    std::printf("%s\n", doc.dump(2).c_str());
  else
    print_table(doc);
}

}  // namespace

void add_explore_command(CLI::App& app) {
  auto o = std::make_shared<ExploreOptions>();
  auto* c = app.add_subcommand(
      "explore",
      "Choose and run the DEM simulations that narrow a calibrated model's intervals most (resumable)");
  c->add_option("space", o->space_path, "design space file (TOML)")->required();
  c->add_option("-o,--output", o->dir, "output folder")->required();
  c->add_flag("--json", o->json, "print one JSON document (what DIR/rounds.json holds)");
  c->add_option("--threads", o->threads,
                "engine threads of each DEM run (default: one per idle core; kept on resume)");
  c->add_option("--progress-every", o->poll_s, "seconds between progress lines during a run (default 30)");
  c->callback([o] { run_explore(*o); });
}

}  // namespace sift::app
