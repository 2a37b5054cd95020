// The run-file reader (layout in run_file_schema.hpp and docs/run-file.md): the tables, checked row by row,
// and the passings and attempt statistics computed from them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>

#include "hdf5_util.hpp"
#include "run_file_schema.hpp"
#include "sift/core/contact_time.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"
#include "sift/stats/attempt_stats.hpp"
#include "sift/stats/bed.hpp"

namespace sift::core {
namespace {

using namespace run_schema;

// ---- checks of what a run file holds (docs/testing.md, "Fuzzing") ---------------------------------------
//
// A run file's values are input like any other: a damaged or hand-edited file must fail with the path, the
// table and row or attribute, the value and the allowed range, never turn into an out-of-bounds index, a
// huge allocation, an integer overflow or a statistic that is silently wrong. The bounds are far outside
// anything sift simulate writes, and small enough that the statistics' sums stay finite and exact.

// Seconds: a case runs at most 1e6 s (case.cpp, run.end_time_s).
constexpr double kMaxTimeS = 1e9;
// Along-deck positions, m: a deck is at most 100 m long.
constexpr double kMaxAbsPositionM = 1e6;
// One particle's mass, kg (a 1 m sphere of 1e5 kg/m3 is 5.2e4 kg), and a class's summed masses.
constexpr double kMaxParticleMassKg = 1e6;
constexpr double kMaxClassMassKg = 1e22;
// A summary count: exact in a double, and the sum of four cannot overflow int64.
constexpr std::int64_t kMaxCount = std::int64_t{1} << 53;

std::string fmt_value(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string row_field(const std::string& path, const char* table, std::size_t row, const char* column) {
  return path + ":" + table + "[" + std::to_string(row) + "]." + column;
}

void check_real(double v, double lo, double hi, const std::string& path, const char* table, std::size_t row,
                const char* column) {
  if (!(v >= lo && v <= hi))
    throw InputError(row_field(path, table, row, column), fmt_value(v),
                     "a finite number in [" + fmt_value(lo) + ", " + fmt_value(hi) + "]");
}

void check_int(std::int64_t v, std::int64_t lo, std::int64_t hi, const std::string& path, const char* table,
               std::size_t row, const char* column) {
  if (v < lo || v > hi)
    throw InputError(row_field(path, table, row, column), std::to_string(v),
                     "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void check_rows(const std::string& path, std::span<const AttemptEvent> attempts,
                std::span<const OutflowEvent> outflow, std::span<const FeedEvent> feed,
                std::span<const ClassSummary> summary) {
  for (std::size_t i = 0; i < attempts.size(); ++i) {
    const auto& a = attempts[i];
    check_real(a.time_s, 0, kMaxTimeS, path, kAttempts, i, "time_s");
    for (auto [v, name] : {std::pair{a.x, "x"}, {a.y, "y"}, {a.z, "z"}})
      check_real(v, -kMaxAbsPositionM, kMaxAbsPositionM, path, kAttempts, i, name);
    check_real(a.normal_speed, -1e6, 1e6, path, kAttempts, i, "normal_speed");
    check_real(a.tangential_speed, 0, 1e6, path, kAttempts, i, "tangential_speed");
    check_int(a.attempt_number, 1, kMaxAttemptsPerParticle, path, kAttempts, i, "attempt_number");
    // An enum value outside the type reads as all bits set (HDF5's conversion): no outcome.
    check_int(static_cast<int>(a.outcome), 0, 2, path, kAttempts, i, "outcome");
    check_int(static_cast<int>(a.kind), 0, 2, path, kAttempts, i, "kind");
  }
  for (std::size_t i = 0; i < outflow.size(); ++i) {
    const auto& o = outflow[i];
    check_real(o.time_s, 0, kMaxTimeS, path, kOutflow, i, "time_s");
    check_real(o.y, -kMaxAbsPositionM, kMaxAbsPositionM, path, kOutflow, i, "y");
    check_real(o.mass_kg, 0, kMaxParticleMassKg, path, kOutflow, i, "mass_kg");
    // Fed before it left: a residence time >= 0.
    check_real(o.fed_time_s, 0, o.time_s, path, kOutflow, i, "fed_time_s");
    check_int(o.attempts, 0, kMaxAttemptsPerParticle, path, kOutflow, i, "attempts");
    check_int(static_cast<int>(o.kind), 0, 1, path, kOutflow, i, "kind");
  }
  for (std::size_t i = 0; i < feed.size(); ++i) {
    const auto& f = feed[i];
    check_real(f.time_s, 0, kMaxTimeS, path, kFeed, i, "time_s");
    check_real(f.y, -kMaxAbsPositionM, kMaxAbsPositionM, path, kFeed, i, "y");
    check_real(f.mass_kg, 0, kMaxParticleMassKg, path, kFeed, i, "mass_kg");
  }
  for (std::size_t i = 0; i < summary.size(); ++i) {
    const auto& c = summary[i];
    check_real(c.diameter, std::numeric_limits<double>::min(), 1.0, path, kSummary, i, "diameter");
    for (auto [v, name] : {std::pair{c.fed_count, "fed_count"},
                           {c.undersize_count, "undersize_count"},
                           {c.oversize_count, "oversize_count"},
                           {c.on_deck_count, "on_deck_count"}})
      check_int(v, 0, kMaxCount, path, kSummary, i, name);
    for (auto [v, name] : {std::pair{c.fed_mass_kg, "fed_mass_kg"},
                           {c.undersize_mass_kg, "undersize_mass_kg"},
                           {c.oversize_mass_kg, "oversize_mass_kg"},
                           {c.on_deck_mass_kg, "on_deck_mass_kg"}})
      check_real(v, 0, kMaxClassMassKg, path, kSummary, i, name);
  }
}

// An attribute of /parameters, /checkpoint or /summary in [lo, hi]; `why` says where the range comes from.
double checked_attr(double v, double lo, double hi, const std::string& path, const char* object,
                    const char* name, const std::string& why = "") {
  if (!(v >= lo && v <= hi))
    throw InputError(path + ":" + object + "@" + name, fmt_value(v),
                     "a finite number in [" + fmt_value(lo) + ", " + fmt_value(hi) + "]" + why);
  return v;
}

}  // namespace

// ---- reader ------------------------------------------------------------------------------------------

std::vector<AttemptEvent> read_attempt_events(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  return read_table<AttemptEvent>(f.get(), path, kAttempts, attempt_type());
}

std::vector<OutflowEvent> read_outflow_events(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  return read_table<OutflowEvent>(f.get(), path, kOutflow, outflow_type());
}

std::vector<FeedEvent> read_feed_events(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  return read_table<FeedEvent>(f.get(), path, kFeed, feed_type());
}

namespace {
// The stop rule's mark (RunFileWriter::mark_stopped): absent in a run that went to its end time, or that
// is still going.
void read_stop(hid_t fid, const std::string& path, bool& stopped, double& time_s) {
  stopped = false;
  time_s = std::numeric_limits<double>::quiet_NaN();
  if (!h5::exists(fid, kSummary)) return;
  Handle d = open_object(fid, path, kSummary);
  if (!h5::has_attr(d.get(), "stopped_by_rule")) return;
  stopped = h5::read_attr_i64(d.get(), "stopped_by_rule", path, kSummary) != 0;
  if (stopped)
    time_s = checked_attr(h5::read_attr_f64(d.get(), "stop_time_s", path, kSummary), 0, kMaxTimeS, path,
                          kSummary, "stop_time_s");
}
}  // namespace

RunData read_run(const std::string& path, std::optional<double> steady_from_s) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  const hid_t fid = f.get();
  RunData r;
  {
    Handle g = open_object(fid, path, kParameters, true);
    const std::string toml = h5::read_attr_string(g.get(), "case_toml", path, kParameters);
    r.config = parse_case(toml, path + ":/parameters@case_toml");
    r.seed = h5::read_attr_u64(g.get(), "seed", path, kParameters);
    r.config.run.seed = r.seed;
    // Resolved run control, where the writer stored it, wins over the TOML text (command-line overrides);
    // each is held to the range the case file's own key has (case.cpp).
    if (h5::has_attr(g.get(), "end_time_s"))
      r.config.run.end_time_s = checked_attr(h5::read_attr_f64(g.get(), "end_time_s", path, kParameters),
                                             std::numeric_limits<double>::min(), 1e6, path, kParameters,
                                             "end_time_s", " (as run.end_time_s)");
    if (h5::has_attr(g.get(), "steady_from_s")) {
      // Not held below end_time_s: a short window of a case (`sift simulate --end-time` before the case's
      // steady_from_s) is a valid run, analysed with --steady-from.
      const double v = h5::read_attr_f64(g.get(), "steady_from_s", path, kParameters);
      if (!(v >= 0 && v <= 1e6))
        throw InputError(path + ":" + kParameters + "@steady_from_s", fmt_value(v),
                         "a number in [0, 1e6] s (as run.steady_from_s)");
      r.config.run.steady_from_s = v;
    }
    if (h5::has_attr(g.get(), "segments")) {
      const std::int64_t v = h5::read_attr_i64(g.get(), "segments", path, kParameters);
      if (v < 1 || v > 10000)
        throw InputError(path + ":" + kParameters + "@segments", std::to_string(v),
                         "an integer in [1, 10000] (as run.segments)");
      r.config.run.segments = static_cast<int>(v);
    }
    const auto limits = time_step_limits(r.config.material, smallest_diameter(r.config.feed),
                                         r.config.run.max_impact_speed_m_s);
    r.time_step_s = checked_attr(h5::read_attr_f64(g.get(), "time_step_s", path, kParameters),
                                 std::numeric_limits<double>::min(), limits.stability * (1 + 1e-12), path,
                                 kParameters, "time_step_s", " (at most the case's stability limit)");
    r.config.run.time_step_s = r.time_step_s;
  }
  if (steady_from_s) {
    if (!(*steady_from_s >= 0 && std::isfinite(*steady_from_s)))
      throw InputError("steady_from_s", std::to_string(*steady_from_s), ">= 0 s");
    r.config.run.steady_from_s = *steady_from_s;
  }
  const auto attempts = read_table<AttemptEvent>(fid, path, kAttempts, attempt_type());
  const auto outflow = read_table<OutflowEvent>(fid, path, kOutflow, outflow_type());
  const auto feed = read_table<FeedEvent>(fid, path, kFeed, feed_type());
  if (h5::exists(fid, kSummary)) r.summary = read_table<ClassSummary>(fid, path, kSummary, summary_type());
  check_rows(path, attempts, outflow, feed, r.summary);
  // No summary (a file published at a checkpoint before the DEM wrote one): the balance is unknown.
  r.mass_balance_error_kg =
      r.summary.empty() ? std::numeric_limits<double>::quiet_NaN() : mass_balance_error_kg(r.summary);

  // The run's last time: whatever it recorded last (events, snapshots, checkpoint).
  double end = 0;
  for (const auto& e : attempts) end = std::max(end, e.time_s);
  for (const auto& e : outflow) end = std::max(end, e.time_s);
  for (const auto& e : feed) end = std::max(end, e.time_s);
  if (h5::exists(fid, element_path(elements().back(), "time"))) {
    const auto times =
        read_vector<double>(fid, path, element_path(elements().back(), "time"), H5T_NATIVE_DOUBLE);
    const std::string where = path + ":" + element_path(elements().back(), "time");
    for (std::size_t i = 0; i < times.size(); ++i) {
      if (!(times[i] >= 0 && times[i] <= kMaxTimeS))
        throw InputError(where + "[" + std::to_string(i) + "]", fmt_value(times[i]),
                         "a finite number in [0, " + fmt_value(kMaxTimeS) + "]");
      end = std::max(end, times[i]);
    }
  }
  if (h5::exists(fid, kCheckpoint)) {
    Handle d = open_object(fid, path, kCheckpoint);
    end = std::max(end, checked_attr(h5::read_attr_f64(d.get(), "time_s", path, kCheckpoint), 0, kMaxTimeS,
                                     path, kCheckpoint, "time_s"));
  }
  r.end_time_s = end;
  read_stop(fid, path, r.stopped_by_rule, r.stop_time_s);

  const std::vector<double> diameters = r.config.feed.diameters();
  const double steady = r.config.run.steady_from_s;
  r.passing = compute_passing(r.config.design, diameters, outflow, feed, steady, r.config.run.segments);
  r.attempts = compute_attempt_stats(diameters, attempts, outflow, feed, steady);
  f = Handle();  // the snapshot reader opens the file itself
  r.bed = read_bed(path, r.config, diameters.size(), attempts, outflow, feed, steady, r.end_time_s);
  return r;
}

BedProfile read_bed(const std::string& path, const Case& c, std::size_t classes,
                    std::span<const AttemptEvent> attempts, std::span<const OutflowEvent> outflow,
                    std::span<const FeedEvent> feed, double t0, double t1) {
  BedAccumulator bed(c.design, c.material, c.run.segments, classes);
  const SnapshotReader frames(path);
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames.times()[i] >= t0 && frames.times()[i] <= t1) bed.add(frames.frame(i));
  return bed.finish(attempts, outflow, feed, t0, t1);
}

double last_checkpoint_time(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  if (!h5::exists(f.get(), kCheckpoint)) return 0.0;
  Handle d = open_object(f.get(), path, kCheckpoint);
  return h5::read_attr_f64(d.get(), "time_s", path, kCheckpoint);
}

RunStop run_stop(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  RunStop s;
  read_stop(f.get(), path, s.stopped_by_rule, s.stop_time_s);
  return s;
}

bool run_finished(const std::string& path, double end_time_s, double time_step_s) {
  return run_stop(path).stopped_by_rule || last_checkpoint_time(path) >= end_time_s - 1.5 * time_step_s;
}

std::string design_label(const RunData& run, const std::string& source) {
  return run.config.design.name.empty() ? std::filesystem::path(source).stem().string()
                                        : run.config.design.name;
}

}  // namespace sift::core
