#pragma once
// What a DEM run leaves to the process models and calibration, once read: the per-class summary, the
// attempt statistics and the passing over the steady window (docs/run-file.md). Vocabulary, so that the
// attempt statistics compute it and the run-file reader fills it without either library depending on the
// other (docs/architecture.md).
#include <cstdint>
#include <limits>
#include <vector>

#include "sift/core/case.hpp"
#include "sift/core/hazard.hpp"
#include "sift/core/passing_result.hpp"

namespace sift::core {

struct ClassSummary {
  double diameter = 0;  // m
  std::int64_t fed_count = 0, undersize_count = 0, oversize_count = 0, on_deck_count = 0;
  double fed_mass_kg = 0, undersize_mass_kg = 0, oversize_mass_kg = 0, on_deck_mass_kg = 0;
};

/// The attempts of one kind (AttemptKind: landings or crossings) of one size class, over the steady window
/// (docs/physics.md, "Landings and crossings"). NaN throughout when the run file does not tell the kinds
/// apart (written before 2026-12-25).
struct AttemptKindStats {
  std::int64_t attempts = 0, passes = 0;  // closed attempts of this kind begun in the steady window
  // passes / attempts, with its 95 % interval clustered by particle (core::clustered_rate)
  double p = std::numeric_limits<double>::quiet_NaN();
  double p_ci_low = std::numeric_limits<double>::quiet_NaN(),
         p_ci_high = std::numeric_limits<double>::quiet_NaN();
  // attempts of this kind per particle per metre of deck travelled, over the particles that left in the
  // window (as AttemptClassStats::attempts_per_m), with its 95 % interval (log scale, clustered by particle)
  double per_m = std::numeric_limits<double>::quiet_NaN();
  double per_m_ci_low = std::numeric_limits<double>::quiet_NaN();
  double per_m_ci_high = std::numeric_limits<double>::quiet_NaN();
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
  // its 95 % interval, clustered by particle, on the log scale (stats: log_ratio_interval; NaN: fewer
  // than two particles)
  double attempts_per_m_ci_low = std::numeric_limits<double>::quiet_NaN();
  double attempts_per_m_ci_high = std::numeric_limits<double>::quiet_NaN();
  double mean_residence_time_s = 0;
  AttemptKindStats landing, crossing;  // the attempts split by how they began
};

/// The bed on the deck over the steady window, per deck segment (run.segments equal segments of the deck
/// length), from the snapshots and the events (docs/physics.md, "Bed quantities"). Empty vectors when the
/// run has no snapshot in its window (frames == 0).
struct BedProfile {
  int frames = 0;                       // snapshot frames in the steady window
  std::vector<double> holdup_kg_m2;     // mass on the deck per area of deck, time-averaged
  std::vector<double> depth_m;          // 2 x the mass-weighted mean height of centres above the plate
  std::vector<double> mean_diameter_m;  // mass-weighted mean diameter of the spheres there
  std::vector<double> mass_flow_kg_s;  // along the deck through the segment's centre (feed - passed upstream)
  std::vector<double> transport_speed_m_s;  // mass_flow / holdup per metre of deck: the bed's mean speed
  // attempts per particle per metre travelled in each segment, [class][segment] (NaN: nothing travelled)
  std::vector<std::vector<double>> attempts_per_m;
  // passes over the closed attempts begun in each segment, [class][segment] (NaN: none closed there): the
  // p per attempt along the deck, which falls as the bed thins (docs/physics.md, "Bed quantities")
  std::vector<std::vector<double>> p_per_attempt;
  std::vector<std::vector<double>> closed_attempts;  // what p_per_attempt is over, [class][segment]
  // Deck-level figures: the mean depth over the segments holding a bed, the holdup-weighted transport speed
  // (sum of mass flows over sum of holdups per metre), and the bulk density holdup / depth.
  double mean_depth_m = std::numeric_limits<double>::quiet_NaN();
  double transport_speed_m_s_mean = std::numeric_limits<double>::quiet_NaN();
  double bulk_density_kg_m3 = std::numeric_limits<double>::quiet_NaN();
};

struct RunData {
  Case config;  // parsed from /parameters case_toml
  std::uint64_t seed = 0;
  double time_step_s = 0;
  double end_time_s = 0;  // last time reached by the run
  // Whether the case's stop rule (run.stop_when_ci_pp) ended the run before config.run.end_time_s, and
  // when (s; NaN when it did not): the statistics are over the window up to end_time_s, which is then
  // stop_time_s.
  bool stopped_by_rule = false;
  double stop_time_s = std::numeric_limits<double>::quiet_NaN();
  std::vector<ClassSummary> summary;
  PassingResult passing;  // over the steady window, along-deck per run.segments
  std::vector<AttemptClassStats> attempts;
  double mass_balance_error_kg = 0;  // |fed - undersize - oversize - on deck| summed over classes
  BedProfile bed;                    // over the steady window (docs/physics.md, "Bed quantities")
};

}  // namespace sift::core
