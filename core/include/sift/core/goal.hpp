#pragma once
// A design goal for `sift optimize` (docs/user-guide.md, "Screen design by optimisation"): the fitted
// model, the case whose material, vibration, feed and deck length the design keeps, the target, and the
// constraints on the aperture. The file format:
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
// Bars. "proportional": b_x / a_x = b_y / a_y = 1 / sqrt(open_area) - 1, which gives the open area for any
// (a_x, a_y). "kept-side": the kept side keeps the case's bar, and the other side's bar is the one that
// gives the open area (core::bar_for_open_area). Either way the bar of a free side is a fixed multiple of
// its aperture, so min_bar_mm is a lower bound on that aperture. The periodic width is the whole number of
// pitches a_x + b_x nearest the case's width (at least one).
#include <optional>
#include <string>

#include "sift/core/case.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::core {

enum class GoalTarget { kD50, kRecovery };
enum class BarRule { kProportional, kKeptSide };
enum class FeedRateRule { kCase, kPerWidth };

struct ApertureRange {
  double lo = 0, hi = 0;  // m
};

struct Goal {
  std::string origin;     // the goal file, as named on the command line
  std::string fit_path;   // resolved against the goal file's folder
  std::string case_path;  // likewise
  Case base;              // the case the design keeps everything else of

  GoalTarget target = GoalTarget::kD50;
  double d50 = 0;                     // m (target d50)
  double cut = 0;                     // m (target recovery): undersize = classes with d < cut
  double near_size = 0;               // m: the near-size class, one of the feed's
  std::size_t near_class = 0;         // its index in base.feed.classes
  double max_misplaced = 0;           // fraction 0..1 of the near-size class allowed to pass
  std::size_t undersize_classes = 0;  // classes with d < cut (the first ones: diameters increase)

  ApertureRange aperture_x, aperture_y;  // the search box as given (m); a kept side: [kept, kept]
  double open_area = 0;
  bool open_area_from_case = false;
  double min_bar = 0;        // m
  char keep_side = 0;        // 'x', 'y', or 0 (both searched)
  double keep_aperture = 0;  // m, when keep_side
  BarRule bar_rule = BarRule::kProportional;
  FeedRateRule feed_rate = FeedRateRule::kCase;
};

/// Parse and validate a goal; loads the case (errors inside it are reported under goal.case) and checks
/// that the fit file exists. Unknown keys, bad values and constraints no point of the box can meet are
/// InputErrors naming the field, its value and the allowed range. `base_dir` resolves relative paths.
Goal parse_goal(const std::string& toml_text, const std::string& origin, const std::string& base_dir);
Goal load_goal(const std::string& path);

/// Bar of each side as a multiple of its aperture, b = factor a, under the goal's bar rule and open area
/// (for a kept side under "kept-side" the factor is of the kept aperture and reproduces the case's bar).
struct BarFactors {
  double x = 0, y = 0;
};
BarFactors bar_factors(const Goal& g);

/// The design for apertures a_x, a_y (m): bars by the bar rule, width the whole number of pitches nearest
/// the case's, everything else the case's.
ScreenDesign goal_design(const Goal& g, double aperture_x, double aperture_y);

/// The feed of the design: the case's, with the mass rate scaled by width / case width under
/// feed_rate = "per-width".
Feed goal_feed(const Goal& g, const ScreenDesign& design);

/// The apertures the constraints allow: the search box with each side's lower end raised to where its bar
/// reaches min_bar (a kept side: the kept value). parse_goal has checked that it is not empty.
struct FeasibleBox {
  ApertureRange x, y;
  bool x_free = true, y_free = true;  // searched (not kept, and the range is not one point)
};
FeasibleBox feasible_box(const Goal& g);

/// The case text with [deck] aperture_x_mm, aperture_y_mm, bar_x_mm, bar_y_mm, width_mm (and name, when
/// the deck has one: "<name>-optimized") replaced by `design`, [feed] rate_kg_s by `feed_rate_kg_s` when
/// given, and `comment` (lines, each written as a TOML comment) at the top. The result is parsed back and
/// checked against the design; core::RuntimeFailure when the text cannot be rewritten line by line (a
/// [deck] written as an inline table, say).
std::string case_text_with_design(const std::string& case_text, const ScreenDesign& design,
                                  std::optional<double> feed_rate_kg_s, const std::string& comment);

}  // namespace sift::core
