// A study (sift/workflows/study.hpp): its runs as child processes, resumed after a kill, and their analysis.
#include "sift/workflows/study.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "log_line.hpp"
#include "sift/calibration/data_set.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/core/cpu.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/measured_csv.hpp"
#include "sift/io/run_file.hpp"
#include "sift/io/study.hpp"
#include "sift/process_models/registry.hpp"
#include "sift/report/report.hpp"
#include "sift/stats/attempt_stats.hpp"
#include "sift/workflows/child.hpp"
#include "sift/workflows/run_json.hpp"

namespace sift::workflows {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct RunSlot {
  const core::StudyRun* run = nullptr;
  std::string h5, log;
  pid_t pid = -1;
  Clock::time_point started;
  double start_time_s = 0;  // simulated time it resumed from
};

std::string run_file(const std::string& dir, const core::StudyRun& r) {
  return dir + "/runs/" + r.name + ".h5";
}

std::string summary_file(const std::string& dir, const core::StudyRun& r) {
  return dir + "/summaries/" + r.name + ".json";
}

/// The run's summary, when one of this very run (same case text and seed) exists: a study's record of a
/// finished run, enough for the analysis without the run file (which stays on the machine that ran it).
std::optional<nlohmann::json> load_summary(const std::string& dir, const core::StudyRun& r,
                                           const LogSink& sink) {
  std::ifstream in(summary_file(dir, r));
  if (!in) return std::nullopt;
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception&) {
    return std::nullopt;  // half-written by a kill: made again from the run file
  }
  if (!j.contains("case_toml") || j["case_toml"] != r.config.source_text || !j.contains("seed") ||
      j["seed"] != r.seed) {
    detail::log_line(sink, "sift study: %s: summary is of another case text or seed; not used",
                     r.name.c_str());
    return std::nullopt;
  }
  return j;
}

void write_summary(const std::string& dir, const core::StudyRun& r) {
  const std::string h5 = run_file(dir, r);
  nlohmann::json j = run_json(core::read_run(h5));
  j["run_file"] = fs::path(h5).filename().string();
  fs::create_directories(dir + "/summaries");
  const std::string path = summary_file(dir, r), tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.dump(2) << "\n";
    if (!out) throw core::RuntimeFailure("sift study: cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

/// Finished: published (no .partial beside it) with its last checkpoint at the case's end time, or ended
/// there earlier by its stop rule (run.stop_when_ci_pp).
bool finished(const std::string& h5, const core::StudyRun& r) {
  if (!fs::exists(h5) || fs::exists(h5 + ".partial")) return false;
  return core::run_finished(h5, r.config.run.end_time_s, r.config.run.time_step_s);
}

double done_time(const std::string& h5) {
  if (!fs::exists(h5)) return 0.0;
  try {
    return core::last_checkpoint_time(h5);
  } catch (const std::exception&) {  // being renamed this instant: next poll
    return 0.0;
  }
}

/// The wall time each run has used, over all the study's sessions (DIR/wall_s.json).
struct WallLedger {
  std::string path;
  nlohmann::json j = nlohmann::json::object();
  explicit WallLedger(std::string p) : path(std::move(p)) {
    std::ifstream in(path);
    if (in) {
      try {
        in >> j;
      } catch (const std::exception&) {
        j = nlohmann::json::object();
      }
    }
  }
  /// Adds `s` to the run's total; the file is re-read under a lock, since ranks of an MPI study share it.
  void add(const std::string& name, double s) {
    const int fd = open((path + ".lock").c_str(), O_RDWR | O_CREAT, 0644);
    if (fd >= 0) flock(fd, LOCK_EX);
    {
      std::ifstream in(path);
      nlohmann::json now = nlohmann::json::object();
      if (in) {
        try {
          in >> now;
        } catch (const std::exception&) {
          now = nlohmann::json::object();
        }
      }
      j = now.is_object() ? now : nlohmann::json::object();
    }
    j[name] = j.value(name, 0.0) + s;
    const std::string tmp = path + ".tmp";
    {
      std::ofstream out(tmp, std::ios::trunc);
      out << j.dump(2) << "\n";
    }
    fs::rename(tmp, path);
    if (fd >= 0) close(fd);  // releases the lock
  }
  double get(const std::string& name) const { return j.value(name, 0.0); }
};

pid_t spawn_simulate(const std::string& exe, const core::StudyRun& r, const std::string& h5,
                     const std::string& log, int threads, bool resume) {
  std::vector<std::string> args{"simulate",  r.case_path,
                                "-o",        h5,
                                "--seed",    std::to_string(r.seed),
                                "--threads", std::to_string(threads),
                                "--quiet"};
  if (resume) args.push_back("--resume");
  return spawn_sift(exe, args, log);
}

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%dh%02dm%02ds", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60,
                static_cast<int>(s) % 60);
  return b;
}

/// Runs every unfinished run, `concurrent` at a time with `threads` each. Returns the names that failed.
std::vector<std::string> run_all(const core::Study& st, const StudyOptions& o, int concurrent, int threads,
                                 const StudyRank& ranks) {
  const std::string& dir = o.dir;
  const double poll_s = o.poll_s;
  const LogSink& sink = o.log;
  WallLedger wall(dir + "/wall_s.json");
  std::vector<const core::StudyRun*> todo;
  double total = 0, done0 = 0;
  for (std::size_t i = 0; i < st.runs.size(); ++i) {
    // Over MPI ranks, run i belongs to rank i mod size: a fixed split, so that a rerun after a rank died
    // gives each rank the same runs and only the unfinished ones are done again.
    if (static_cast<int>(i % static_cast<std::size_t>(ranks.size)) != ranks.rank) continue;
    const core::StudyRun& r = st.runs[i];
    total += r.config.run.end_time_s;
    const std::string h5 = run_file(dir, r);
    const bool summarised = load_summary(dir, r, sink).has_value();
    if (summarised || finished(h5, r)) {
      if (!summarised) write_summary(dir, r);
      done0 += r.config.run.end_time_s;
      detail::log_line(sink, "sift study: %s finished before (%s wall)", r.name.c_str(),
                       hms(wall.get(r.name)).c_str());
    } else {
      done0 += done_time(h5);
      todo.push_back(&r);
    }
  }
  detail::log_line(sink, "sift study: %zu of %zu runs to do, %d at a time with %d thread%s each", todo.size(),
                   st.runs.size(), concurrent, threads, threads == 1 ? "" : "s");
  std::vector<RunSlot> active;
  std::vector<std::string> failed;
  std::size_t next = 0;
  const auto t0 = Clock::now();
  auto last_line = t0;
  std::map<std::string, double> final_done;  // simulated seconds of runs that ended this session
  while (next < todo.size() || !active.empty()) {
    while (next < todo.size() && static_cast<int>(active.size()) < concurrent) {
      const core::StudyRun& r = *todo[next++];
      RunSlot s;
      s.run = &r;
      s.h5 = run_file(dir, r);
      s.log = dir + "/runs/" + r.name + ".log";
      const bool resume = fs::exists(s.h5);
      if (!resume) fs::remove(s.h5 + ".partial");  // a partial never published holds nothing to resume
      s.start_time_s = done_time(s.h5);
      s.pid = spawn_simulate(o.sift_executable, r, s.h5, s.log, threads, resume);
      s.started = Clock::now();
      detail::log_line(sink, "sift study: %s %s (t = %.2f of %.2f s)", resume ? "resuming" : "starting",
                       r.name.c_str(), s.start_time_s, r.config.run.end_time_s);
      active.push_back(s);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    for (auto it = active.begin(); it != active.end();) {
      int status = 0;
      if (waitpid(it->pid, &status, WNOHANG) != it->pid) {
        ++it;
        continue;
      }
      const double w = std::chrono::duration<double>(Clock::now() - it->started).count();
      wall.add(it->run->name, w);
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      if (ok) write_summary(dir, *it->run);
      if (ok) {
        final_done[it->run->name] = it->run->config.run.end_time_s - it->start_time_s;
        detail::log_line(sink, "sift study: %s done in %s (this session), %s in all", it->run->name.c_str(),
                         hms(w).c_str(), hms(wall.get(it->run->name)).c_str());
      } else {
        failed.push_back(it->run->name);
        detail::log_line(sink, "sift study: %s FAILED (exit %d); see %s", it->run->name.c_str(),
                         WIFEXITED(status) ? WEXITSTATUS(status) : -1, it->log.c_str());
      }
      it = active.erase(it);
    }
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_line).count() >= poll_s) {
      last_line = now;
      double done = done0;
      for (const auto& [n, d] : final_done) done += d;
      std::string line;
      for (const auto& s : active) {
        const double t = done_time(s.h5);
        done += std::max(0.0, t - s.start_time_s);
        char b[128];
        std::snprintf(b, sizeof b, " %s %.2f/%.2f s;", s.run->name.c_str(), t, s.run->config.run.end_time_s);
        line += b;
      }
      const double el = std::chrono::duration<double>(now - t0).count();
      const double rate = (done - done0) / std::max(el, 1e-9);
      const double eta = rate > 0 ? (total - done) / rate : NAN;
      detail::log_line(sink, "sift study: %.1f of %.1f simulated s (%.0f %%), ETA %s |%s", done, total,
                       100 * done / total, hms(eta).c_str(), line.c_str());
    }
  }
  return failed;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw core::InputError("-o", path, "a writable folder");
  out << j.dump(2) << "\n";
}

/// The spread of % passing between seeds of one case: per class the seeds' values and the difference
/// of the first two against its standard error from the runs' own dispersed binomial variances.
nlohmann::json seed_spread(const std::vector<std::pair<const core::StudyRun*, core::RunData>>& runs) {
  std::map<std::string, std::vector<const core::RunData*>> by_case;
  for (const auto& [r, d] : runs) by_case[r->case_path].push_back(&d);
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [path, list] : by_case) {
    if (list.size() < 2) continue;
    nlohmann::json classes = nlohmann::json::array();
    for (std::size_t k = 0; k < list[0]->passing.classes.size(); ++k) {
      nlohmann::json pct = nlohmann::json::array();
      for (const auto* d : list) pct.push_back(100.0 * d->passing.classes[k].fraction_passing);
      const auto& a = list[0]->passing.classes[k];
      const auto& b = list[1]->passing.classes[k];
      auto var = [](const core::ClassPassing& c) {
        const double n = core::binomial_trials(c), p = c.fraction_passing;
        return n > 0 ? c.dispersion * p * (1 - p) / n : NAN;
      };
      const double se = 100.0 * std::sqrt(var(a) + var(b));
      const double diff = 100.0 * (b.fraction_passing - a.fraction_passing);
      classes.push_back({{"diameter_mm", core::units::to_mm(a.diameter)},
                         {"percent_passing", pct},
                         {"difference_percentage_points", diff},
                         {"difference_std_error_percentage_points", number(se)},
                         {"difference_z", number(se > 0 ? diff / se : NAN)}});
    }
    out.push_back({{"case", path}, {"design", list[0]->config.design.name}, {"classes", classes}});
  }
  return out;
}

/// The bed per design, segment and class beside study.csv (which is the fit input, in the measured-data
/// format): what the models' bed terms are compared with (docs/physics.md, "Bed quantities"). One row per
/// segment and class; the segment's bed columns repeat over its classes, the class's deck-level residence
/// time over its segments. Designs without a bed (summaries written before the bed quantities) have no rows.
void write_bed_csv(const std::string& path, const std::vector<calibration::DesignData>& designs,
                   const std::vector<const core::RunData*>& runs) {
  auto num = [](double v) {
    char b[32];
    if (!std::isfinite(v)) return std::string();
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  std::string out =
      "design,segment,segment_centre_mm,diameter_mm,attempts_per_m,holdup_kg_m2,depth_mm,depth_diameters,"
      "mean_diameter_mm,mass_flow_kg_s,transport_speed_m_s,mean_residence_time_s\n";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const core::RunData& r = *runs[k];
    const core::BedProfile& b = r.bed;
    const std::size_t segments = b.holdup_kg_m2.size();
    const double length = r.config.design.length;
    for (std::size_t s = 0; s < segments; ++s) {
      const double depth = s < b.depth_m.size() ? b.depth_m[s] : NAN;
      const double dmean = s < b.mean_diameter_m.size() ? b.mean_diameter_m[s] : NAN;
      for (std::size_t c = 0; c < r.attempts.size(); ++c) {
        const auto& a = r.attempts[c];
        const double apm =
            c < b.attempts_per_m.size() && s < b.attempts_per_m[c].size() ? b.attempts_per_m[c][s] : NAN;
        out += designs[k].name + "," + std::to_string(s + 1) + "," +
               num(1e3 * length * (static_cast<double>(s) + 0.5) / static_cast<double>(segments)) + "," +
               num(1e3 * a.diameter) + "," + num(apm) + "," + num(b.holdup_kg_m2[s]) + "," +
               num(1e3 * depth) + "," + num(depth / dmean) + "," + num(1e3 * dmean) + "," +
               num(s < b.mass_flow_kg_s.size() ? b.mass_flow_kg_s[s] : NAN) + "," +
               num(s < b.transport_speed_m_s.size() ? b.transport_speed_m_s[s] : NAN) + "," +
               num(a.mean_residence_time_s) + "\n";
      }
    }
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw core::InputError("bed CSV", path, "a writable path");
  f << out;
}

StudyOutcome analyse(const core::Study& st, const StudyOptions& o) {
  const std::string& dir = o.dir;
  const LogSink& sink = o.log;
  fs::create_directories(dir + "/summaries");
  fs::create_directories(dir + "/fits");
  for (const auto& e : fs::directory_iterator(dir + "/fits"))  // a model no longer fitted leaves no file
    if (e.path().extension() == ".json") fs::remove(e.path());
  WallLedger wall(dir + "/wall_s.json");
  std::vector<std::pair<const core::StudyRun*, core::RunData>> runs;
  nlohmann::json runs_json = nlohmann::json::array();
  std::vector<calibration::DesignData> fit_data;
  std::vector<std::pair<std::string, core::RunData>> report_runs;
  for (const auto& r : st.runs) {
    auto summary = load_summary(dir, r, sink);
    if (!summary && finished(run_file(dir, r), r)) {
      write_summary(dir, r);
      summary = load_summary(dir, r, sink);
    }
    if (!summary) {
      detail::log_line(sink, "sift study: %s not finished: left out of the analysis", r.name.c_str());
      continue;
    }
    const std::string source = summary_file(dir, r);
    core::RunData d = run_from_json(*summary, source);
    runs_json.push_back({{"name", r.name},
                         {"case", r.case_path},
                         {"seed", r.seed},
                         {"fitted", r.first_seed},
                         {"end_time_s", d.end_time_s},
                         {"wall_s", wall.get(r.name)},
                         {"mass_balance_error_kg", number(d.mass_balance_error_kg)},
                         {"steady_window", (*summary)["steady_window"]}});
    if (r.first_seed) {
      calibration::DesignData dd = calibration::from_run(d, source);
      fit_data.push_back(std::move(dd));
      report_runs.emplace_back(source, d);
    }
    runs.emplace_back(&r, std::move(d));
  }
  if (runs.empty()) throw core::RuntimeFailure("sift study: no finished run to analyse in " + dir);

  // Every fitted design's passings in the measured-data format: `sift fit DIR/study.csv` refits them.
  std::vector<core::MeasuredDesign> csv;
  for (const auto& dd : fit_data) {
    core::MeasuredDesign m;
    m.design = dd.design;
    m.feed = dd.feed;
    m.segments = dd.segments;
    m.passing = dd.observed;
    csv.push_back(std::move(m));
  }
  core::write_measured_csv(dir + "/study.csv", csv);
  std::vector<const core::RunData*> fitted_runs;
  for (const auto& [r, d] : runs)
    if (r->first_seed) fitted_runs.push_back(&d);
  write_bed_csv(dir + "/bed.csv", fit_data, fitted_runs);

  std::vector<std::string> models = st.models;
  // By default every model that DEM passings alone can determine: the bed-* models split p into a
  // single-particle law and a bed ratio, which only probe data tell apart (docs/models.md).
  if (models.empty())
    for (const auto& m : process_models::model_registry())
      if (m.name.rfind("bed-", 0) != 0) models.push_back(m.name);
  nlohmann::json fits = nlohmann::json::array();
  std::vector<std::string> fit_files;
  for (const auto& name : models) {
    const auto& model = process_models::find_model(name);
    calibration::FitOptions fo;
    nlohmann::json entry = {{"model", name}};
    try {
      const auto fit = calibration::fit_model(model, fit_data, fo);
      const std::string path = dir + "/fits/" + name + ".json";
      write_json(path, calibration::fit_file_json(fit, fit_data, path));
      fit_files.push_back(path);
      double loo_sum = 0, loo_max = 0;
      int loo_n = 0;
      for (const auto& l : fit.leave_one_out) {
        for (const auto& c : l.classes) {
          const double e = std::abs(c.predicted_percent - c.observed_percent);
          loo_sum += e * e;
          loo_max = std::max(loo_max, e);
          ++loo_n;
        }
      }
      entry.update(
          {{"aic", number(fit.aic)},
           {"r2", number(fit.r2)},
           {"rmse_percentage_points", number(100 * fit.rmse)},
           {"n_points", fit.n_points},
           {"parameters", fit.parameters.size()},
           {"leave_one_out_rmse_percentage_points", number(loo_n ? std::sqrt(loo_sum / loo_n) : NAN)},
           {"leave_one_out_max_error_percentage_points", number(loo_n ? loo_max : NAN)}});
    } catch (const core::InputError& e) {  // too few points for this model, say: recorded, not fatal
      entry["error"] = e.what();
    }
    fits.push_back(entry);
  }
  auto best = [&](const char* key) -> nlohmann::json {
    const nlohmann::json* b = nullptr;
    for (const auto& f : fits)
      if (f.contains(key) && f[key].is_number() && (!b || f[key].get<double>() < (*b)[key].get<double>()))
        b = &f;
    return b ? (*b)["model"] : nlohmann::json(nullptr);
  };
  write_json(dir + "/fits/summary.json",
             {{"models", fits},
              {"best_by_aic", best("aic")},
              {"best_by_leave_one_out", best("leave_one_out_rmse_percentage_points")}});

  report::ReportOptions ro;
  ro.run_data = std::move(report_runs);
  ro.fits = fit_files;
  ro.output = dir + "/report.html";
  if (!o.gnuplot.empty()) ro.gnuplot = o.gnuplot;
  report::write_report(ro);

  write_json(dir + "/study.json", {{"study", st.name},
                                   {"runs", runs_json},
                                   {"seed_spread", seed_spread(runs)},
                                   {"best_by_aic", best("aic")},
                                   {"best_by_leave_one_out", best("leave_one_out_rmse_percentage_points")}});
  StudyOutcome out;
  out.analysed = true;
  out.dir = dir;
  out.runs = runs.size();
  out.models = models.size();
  return out;
}

}  // namespace

StudyOutcome run_study(const StudyOptions& o) {
  const core::Study st = core::load_study(o.study_path);
  for (const auto& m : st.models) process_models::find_model(m);  // unknown model: exit 2 before running
  if (o.concurrent == 0 || o.concurrent > 1024)
    throw core::InputError("--concurrent", std::to_string(o.concurrent), "[1, 1024]");
  std::error_code ec;
  fs::create_directories(o.dir + "/runs", ec);
  if (ec) throw core::InputError("-o", o.dir, "a folder that can be created and written");
  const StudyRank ranks = o.ranks.join ? o.ranks.join() : StudyRank{};
  auto ranks_sum = [&](std::int64_t v) { return o.ranks.sum ? o.ranks.sum(v) : v; };
  auto ranks_finalize = [&] {
    if (o.ranks.leave) o.ranks.leave();
  };
  // The ranks on one machine share its idle cores.
  const int cores = std::max(1, core::default_threads() / ranks.local_size);
  int concurrent = o.concurrent > 0 ? o.concurrent : st.concurrent_runs;
  // Separate single-thread runs use the cores at least as well as threads within a run (no barrier, no
  // serial feed or bookkeeping), and a busy core slows one of them instead of stalling every step of a
  // threaded one: as many runs at once as there are cores, unless there are fewer runs.
  if (concurrent <= 0) concurrent = std::min<int>(cores, static_cast<int>(st.runs.size()));
  // Threads fixed for the whole study (results are bit-identical for a given count, so a resumed run
  // must keep its count): the cores shared among the runs that run at once.
  const int threads = st.threads_per_run > 0 ? st.threads_per_run : std::max(1, cores / concurrent);
  std::int64_t failed = 0;
  if (!o.no_run) failed = static_cast<std::int64_t>(run_all(st, o, concurrent, threads, ranks).size());
  failed = ranks_sum(failed);  // every rank waits here for the others' runs
  if (failed > 0) {
    ranks_finalize();
    throw core::RuntimeFailure("sift study: " + std::to_string(failed) +
                               " run(s) failed; rerun the same command to resume them");
  }
  StudyOutcome out;
  if (ranks.rank == 0) out = analyse(st, o);  // one writer of the study's outputs
  ranks_finalize();
  return out;
}

}  // namespace sift::workflows
