#pragma once
// What a fit is made of: per design, the geometry and feed that a model needs to predict, and the
// observed counts that the binomial weights come from. A DEM run (run.h5) and a measured CSV both
// become DesignData, so that calibration never needs the DEM.
#include <string>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/io/measured_csv.hpp"

namespace sift::core {
struct RunData;
}

namespace sift::calibration {

/// Microscopic statistics of one class: attempts observed and how many passed (DEM only).
struct AttemptPoint {
  double diameter = 0;  // m
  double attempts = 0;
  double passes = 0;
  double dispersion = 1;  // variance of passes / attempts over the binomial one (clustering by particle)
};

/// Attempts per particle per metre of deck of one class, with its 95 % interval (DEM only: the interval
/// clustered by particle, on the log scale; docs/physics.md, "Intervals").
struct AttemptRatePoint {
  double diameter = 0;                       // m
  double rate = 0, ci_low = 0, ci_high = 0;  // 1/m
};

/// A value with its 95 % interval, as the DEM states it.
struct Estimate {
  double value = 0, ci_low = 0, ci_high = 0;
};

/// The attempts of one class by kind (DEM only; docs/physics.md, "Landings and crossings"): each kind's
/// p per attempt and attempts per metre with their intervals (clustered by particle). A member whose
/// interval is not finite and positive (a kind the class never made) is left out: `has` says which.
struct AttemptKindPoint {
  double diameter = 0;  // m
  Estimate p_landing, p_crossing, landings_per_m, crossings_per_m;
  bool has_p_landing = false, has_p_crossing = false, has_landings_per_m = false, has_crossings_per_m = false;
};

struct DesignData {
  std::string name;    // label in reports (design name, or the file's stem)
  std::string source;  // the file it came from
  core::ScreenDesign design;
  core::Feed feed;
  int segments = 1;              // deck segments of the along-deck observation and of the predictions
  core::PassingResult observed;  // with counts; along_deck_fraction empty when not observed
  std::vector<AttemptPoint> attempts;
  std::vector<AttemptRatePoint> attempt_rates;  // classes with a rate and a finite, positive interval
  std::vector<AttemptKindPoint> attempt_kinds;  // classes whose run told landings from crossings
  /// Single-particle p per attempt from the passage probe (`sift passage --json`) on this design: what
  /// the model's single-particle law is fitted to (docs/models.md, "Multi-fidelity calibration"). A
  /// probe-only design has no `observed` classes.
  std::vector<AttemptPoint> probe;
};

/// The designs of a `sift passage --json` document: one per document, named after the case's deck with
/// " (probe)", with one probe point per diameter (attempts and passes summed from its life table, the
/// dispersion as printed). `origin` names the file in errors.
DesignData from_passage_json(const std::string& text, const std::string& origin);

DesignData from_measured(const core::MeasuredDesign& m, const std::string& source);
DesignData from_run(const core::RunData& run, const std::string& source);

/// Load every input: *.csv through core::read_measured_csv (several designs per file), *.json as passage
/// probe results (from_passage_json), anything else as a run file through core::read_run. Throws
/// core::InputError for unreadable or malformed inputs.
std::vector<DesignData> load_inputs(const std::vector<std::string>& paths);

/// Only CSV inputs (no HDF5 needed): what tests and lab-only tools use.
std::vector<DesignData> load_csv(const std::string& path);

}  // namespace sift::calibration
