#pragma once
// The goal file of `sift optimize` (docs/user-guide.md, "Screen design by optimisation"): a core::Goal with
// the fitted model it is searched on. The file format:
//
//   [goal]
//   fit = "fits/shape-constant.json"   # relative to the goal file
//   case = "../cases/base.toml"        # relative to the goal file
//   target = "d50"                     # or "recovery"
//   d50_mm = 3.0                       # target = "d50": the cut size wanted
//   # target = "recovery": maximise the undersize recovery (mass-weighted % passing of the classes
//   # below cut_mm) with at most max_misplaced_percent of the near_size_mm class passing
//   # cut_mm = 3.0, near_size_mm = 3.25, max_misplaced_percent = 10
//
//   [constraints]
//   aperture_x_mm = [2.5, 6]     # search box of each free side
//   aperture_y_mm = [2.5, 14]
//   open_area = "case"           # or a number in (0, 1)
//   min_bar_mm = 1.0             # every bar at least this (default 0)
//   keep_aperture = "x"          # optional: this side is not searched ...
//   keep_aperture_mm = 3.5       # ... and kept at this value (default: the case's)
//   bar_rule = "proportional"    # or "kept-side" (the reference paper's series; needs keep_aperture)
//   feed_rate = "case"           # or "per-width": scale the feed rate with the width (same load per metre)
//
// The bar rules and the width are core::Goal's (sift/core/goal.hpp).
#include <optional>
#include <string>

#include "sift/core/goal.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::core {

/// Parse and validate a goal; loads the case (errors inside it are reported under goal.case) and checks
/// that the fit file exists. Unknown keys, bad values and constraints no point of the box can meet are
/// InputErrors naming the field, its value and the allowed range. `base_dir` resolves relative paths.
Goal parse_goal(const std::string& toml_text, const std::string& origin, const std::string& base_dir);
Goal load_goal(const std::string& path);

/// The case text with [deck] aperture_x_mm, aperture_y_mm, bar_x_mm, bar_y_mm, width_mm (and name, when
/// the deck has one: "<name>-optimized") replaced by `design`, [feed] rate_kg_s by `feed_rate_kg_s` when
/// given, and `comment` (lines, each written as a TOML comment) at the top. The result is parsed back and
/// checked against the design; core::RuntimeFailure when the text cannot be rewritten line by line (a
/// [deck] written as an inline table, say).
std::string case_text_with_design(const std::string& case_text, const ScreenDesign& design,
                                  std::optional<double> feed_rate_kg_s, const std::string& comment);

}  // namespace sift::core
