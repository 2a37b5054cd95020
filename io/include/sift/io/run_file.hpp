#pragma once
// run.h5: the file a DEM run leaves behind (docs/run-file.md), and the reader that turns it into passings
// and attempt statistics for process models and calibration (which never see the DEM itself).
//
// Layout (H5MD conventions where they fit; every dataset carries a `unit` attribute):
//   /h5md                      attributes: version, creator "sift", creator_version
//   /parameters                attributes: case_toml (resolved case text), sift_version, seed, time_step_s
//   /particles/deck/{position,velocity,diameter,size_class,id}/{step,time,value}  snapshots, chunked per
//                              frame, deflate + shuffle; an XDMF sidecar RUN.xdmf points ParaView at them
//   /events/attempts, /events/outflow, /events/feed   append-only compound tables (core/events.hpp)
//   /summary                   per class: diameter, fed/undersize/oversize/on-deck count and mass
//   /checkpoint                opaque state blob of the DEM (for --resume), with step and time attributes
//
// Never half-written: the writer appends into RUN.h5.partial and publishes RUN.h5 atomically at every
// checkpoint (and at the end) by copying the partial and renaming, so a killed run leaves the last
// checkpointed file intact.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sift/core/case.hpp"
#include "sift/core/events.hpp"
#include "sift/core/hazard.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/vec3.hpp"

namespace sift::core {

struct ClassSummary {
  double diameter = 0;  // m
  std::int64_t fed_count = 0, undersize_count = 0, oversize_count = 0, on_deck_count = 0;
  double fed_mass_kg = 0, undersize_mass_kg = 0, oversize_mass_kg = 0, on_deck_mass_kg = 0;
};

/// One snapshot frame of the particles on the deck (deck frame, SI).
struct Snapshot {
  std::int64_t step = 0;
  double time_s = 0;
  std::span<const Vec3> position;
  std::span<const Vec3> velocity;
  std::span<const double> diameter;
  std::span<const std::int32_t> size_class;
  std::span<const std::uint64_t> id;
};

class RunFileWriter {
 public:
  /// Start a new run file at `path` (any existing file is replaced only at the first publish).
  RunFileWriter(const std::string& path, const Case& c, std::uint64_t seed, double time_step_s);
  /// Reopen a published run file to continue it after its last checkpoint (for --resume).
  static std::unique_ptr<RunFileWriter> resume(const std::string& path);
  ~RunFileWriter();
  RunFileWriter(const RunFileWriter&) = delete;
  RunFileWriter& operator=(const RunFileWriter&) = delete;

  void append(std::span<const AttemptEvent> events);
  void append(std::span<const OutflowEvent> events);
  void append(std::span<const FeedEvent> events);
  void write_snapshot(const Snapshot& s);
  void write_summary(std::span<const ClassSummary> classes);
  /// Store the DEM state and publish the file atomically.
  void checkpoint(std::span<const std::byte> state, std::int64_t step, double time_s);
  /// The last stored checkpoint (empty when none), for resume.
  std::vector<std::byte> last_checkpoint(std::int64_t* step, double* time_s) const;
  /// Flush and publish: the final file.
  void finish();

  const std::string& case_toml() const;

 private:
  struct Impl;
  explicit RunFileWriter(std::unique_ptr<Impl> impl);  // used by resume()
  std::unique_ptr<Impl> impl_;
};

/// Statistics of one size class computed from the events of a run (docs/physics.md).
struct AttemptClassStats {
  double diameter = 0;        // m
  std::int64_t attempts = 0;  // closed attempts (passes + failures) started in the steady window
  std::int64_t passes = 0;
  double p_single_attempt = 0;  // passes / attempts
  // 95 % interval of p_single_attempt, clustered by particle (core::clustered_rate), and its dispersion
  // factor (cluster-robust variance / binomial variance, >= 1).
  double p_ci_low = 0, p_ci_high = 0;
  double p_dispersion = 1;
  // Mean attempt number at passage, over particles that passed: conditional on passing, so it is not
  // 1 / p when particles are censored (leave as oversize, or are on the deck when the run ends).
  double mean_attempts_to_pass = 0;
  std::vector<std::int64_t> attempts_to_pass_histogram;  // [k-1] = number passed at attempt k
  // Life table of the particles fed in the steady window, followed until they pass or are censored.
  std::vector<HazardRow> hazard;
  std::int64_t life_table_particles = 0;
  double constant_hazard_p_value = 0;  // test of h(k) = p for all k on the censored data (NaN: too few)
  int constant_hazard_dof = 0;
  double geometric_law_p_value = 0;  // the same test: independent attempts of one p <=> geometric law
  double attempts_per_m = 0;         // attempts per particle per metre of deck travelled
  double mean_residence_time_s = 0;
};

struct RunData {
  Case config;  // parsed from /parameters case_toml
  std::uint64_t seed = 0;
  double time_step_s = 0;
  double end_time_s = 0;  // last time reached by the run
  std::vector<ClassSummary> summary;
  PassingResult passing;  // over the steady window, along-deck per run.segments
  std::vector<AttemptClassStats> attempts;
  double mass_balance_error_kg = 0;  // |fed - undersize - oversize - on deck| summed over classes
};

/// Read a run file and compute passings and attempt statistics. Errors name the file and dataset.
/// `steady_from_s`, when given, replaces the run's own start of the steady window (a window chosen after
/// the run, e.g. once the outflow is seen to have settled).
RunData read_run(const std::string& path, std::optional<double> steady_from_s = std::nullopt);

/// The simulated time of a run file's last checkpoint (0 when it has none yet), without reading its
/// tables: what a study polls to follow its runs. InputError when the file cannot be opened.
double last_checkpoint_time(const std::string& path);

/// The name a run's design goes by in fits and reports: the case's deck name, or else the file's stem.
std::string design_label(const RunData& run, const std::string& source);

/// The raw tables, for tests and reports.
std::vector<AttemptEvent> read_attempt_events(const std::string& path);
std::vector<OutflowEvent> read_outflow_events(const std::string& path);
std::vector<FeedEvent> read_feed_events(const std::string& path);

}  // namespace sift::core
