#pragma once
// A design goal for `sift optimize` (docs/user-guide.md, "Screen design by optimisation"): the case whose
// material, vibration, feed and deck length the design keeps, the target, and the constraints on the
// aperture; and the designs those constraints give. The goal file that holds one is read by the
// input/output library (sift/io/goal.hpp, which also describes its format).
//
// Bars. "proportional": b_x / a_x = b_y / a_y = 1 / sqrt(open_area) - 1, which gives the open area for any
// (a_x, a_y). "kept-side": the kept side keeps the case's bar, and the other side's bar is the one that
// gives the open area (core::bar_for_open_area). Either way the bar of a free side is a fixed multiple of
// its aperture, so min_bar_mm is a lower bound on that aperture. The periodic width is the whole number of
// pitches a_x + b_x nearest the case's width (at least one).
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

}  // namespace sift::core
