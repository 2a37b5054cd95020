#pragma once
// The space file of `sift explore` (docs/user-guide.md, "Choosing the next simulation"): a
// core::ExploreSpace. The file format:
//
//   [explore]
//   model = "shape-constant"          # the process model fitted each round (sift fit --list-models)
//   case = "../cases/base.toml"       # the template of every DEM run: material, vibration, feed, deck
//                                     # length, run control; relative to the space file
//   data = ["../../out/study/summaries/*.json"]  # inputs already there (run files, measured CSV, probe
//                                     # JSON, study summaries); patterns with * ? [...] in the file name
//   budget_runs = 3                   # DEM runs at most (0: fit and rank once, run nothing)
//   target_width_pp = 2.0             # stop once every candidate's widest 95 % interval is narrower
//   criterion = "widest_class_interval"   # the only one so far (the default)
//   end_time_s = 0.4                  # optional: the runs' end time instead of the case's
//   steady_from_s = 0.1               # optional: the runs' steady window start instead of the case's
//   seed = 1                          # optional: the runs' seed instead of the case's run.seed
//   feed_rate = "case"                # or "per-width": the case's rate scaled by width / case width
//
//   [candidates]                      # either a list ...
//   designs = [{aperture_x_mm = 3.5, aperture_y_mm = 7, bar_x_mm = 3, bar_y_mm = 6}, ...]
//   # ... or a grid: `points` values per axis from lo to hi, evenly spaced (one value if lo = hi)
//   aperture_x_mm = [3.5, 14]
//   aperture_y_mm = [3.5, 14]
//   points = 4
//   open_area = "case"                # or a number in (0, 1): the open area of bars not given
//
// The bars of candidates that do not give them, and the width, are core::explore_design's
// (sift/core/explore.hpp).
#include <string>

#include "sift/core/explore.hpp"

namespace sift::core {

/// Parse and validate a space; loads the case (errors inside it are reported under explore.case),
/// expands the data patterns and builds every candidate's case text (a candidate the case cannot take is
/// an error naming candidates.designs[k] or the grid). Unknown keys and bad values are InputErrors naming
/// the field, its value and the allowed range. `base_dir` resolves relative paths.
ExploreSpace parse_space(const std::string& toml_text, const std::string& origin,
                         const std::string& base_dir);
ExploreSpace load_space(const std::string& path);

}  // namespace sift::core
