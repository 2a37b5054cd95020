#pragma once
// An optimisation (`sift optimize GOAL.toml`): the aperture (a_x, a_y and the bars by the goal's rule) that
// meets a target according to a fitted model (calibration/optimize.hpp), written as a case file: the
// goal's case with its [deck] geometry replaced. With `verify` it runs the DEM of that case (a `sift
// simulate` child process, as a study runs its cases) and compares the simulated passings with the
// prediction's intervals.
//
// Beside the design file DESIGN.toml the verification writes DESIGN.h5 (its run, resumed when a killed
// verification of this very design left it; a run of another design is kept as DESIGN.h5.previous) and
// DESIGN.verify.log.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sift/calibration/optimize.hpp"
#include "sift/core/goal.hpp"
#include "sift/stats/attempt_stats.hpp"
#include "sift/workflows/log.hpp"

namespace sift::workflows {

struct OptimizeOptions {
  std::string goal_path;  // the goal file (TOML)
  std::string output;     // the design's case file; empty: GOAL-design.toml in the working directory
  bool verify = false;    // run the DEM of the design and compare
  std::optional<double> verify_end_time;  // s: the verification run's simulated time (default the case's)
  std::optional<int> threads;             // threads of the verification run (default sift simulate's)
  std::string sift_executable;            // the `sift` binary the verification run is a child of (child.hpp)
  LogSink log;                            // progress lines; empty: stderr
};

/// One class of the verification: the prediction's band against the DEM's passing.
struct VerifiedClass {
  double diameter = 0;          // m
  calibration::Band predicted;  // fraction
  double simulated = 0;         // fraction
  core::Interval simulated_ci;
  bool inside = false;   // the DEM value inside the prediction's interval
  bool overlap = false;  // the DEM's own interval overlaps the prediction's
  /// Against the total band (parameter + model discrepancy), where the fit has one (Verification::total).
  calibration::Band predicted_total;
  bool inside_total = false;
};

struct Verification {
  std::string run_file, log;
  double end_time_s = 0, steady_from_s = 0;
  std::vector<VerifiedClass> classes;
  double simulated_target = 0;  // d50 (m) or recovery (fraction) of the DEM run
  bool target_inside = false;
  bool total = false;  // the fit has a model discrepancy: the *_total fields are set
  bool target_inside_total = false;
};

/// Everything an optimisation found and wrote.
struct OptimizeOutcome {
  core::Goal goal;
  calibration::CalibratedModel model;
  calibration::OptimizeResult result;
  std::string design_path;  // the case file written
  std::optional<Verification> verify;
  double total_wall_s = 0;  // the whole call, verification included
};

/// Finds the design, writes its case file (atomically) and, with `verify`, runs and compares its DEM.
/// core::InputError for a bad goal, fit file or option (the message names the flag, as the command line
/// spells it); core::RuntimeFailure when the verification run fails (the message ends with its log's tail).
OptimizeOutcome run_optimize(const OptimizeOptions& options);

/// The document `sift optimize --json` prints.
nlohmann::json optimize_json(const OptimizeOutcome& outcome);

/// The sentences the design file's comment and the printed summary share: the goal's target, the model's
/// prediction at the optimum (with its 95 % interval when the fit has one), and the design's geometry.
std::string target_text(const core::Goal& goal);
std::string predicted_text(const core::Goal& goal, const calibration::OptimizeResult& result);
std::string design_text(const core::ScreenDesign& design);

}  // namespace sift::workflows
