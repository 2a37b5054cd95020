#pragma once
// Measured (lab) passings as CSV, so that they can be fitted exactly like DEM runs. One row per design,
// size class and (optionally) deck segment:
//   design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,passed
// `segment` empty: overall passing of the class; 1..S: what passed in deck segment S of equal length,
// counted from the feed end (S is the largest segment of the design; absent segments passed nothing).
// `fed` and `passed` are particle counts (not fractions): they set the binomial weights of a fit.
// Blank lines and lines starting with '#' are skipped. Any malformed entry is a core::InputError whose
// field names the origin, line and column ("lab.csv:7:diameter_mm (column 7)").
#include <string>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::core {

struct MeasuredDesign {
  ScreenDesign design;  // geometry from the CSV; the rest (incline, vibration) keeps ScreenDesign defaults
  /// Classes ascending in diameter; mass fractions inferred from the fed counts of spheres (count d^3),
  /// since a CSV carries no masses. Rate and feed zone keep Feed defaults.
  Feed feed;
  int segments = 0;       // 0 when the design has no along-deck rows
  PassingResult passing;  // counts per class; along_deck_fraction has `segments` entries (or none)
};

std::vector<MeasuredDesign> parse_measured_csv(const std::string& text, const std::string& origin = "<csv>");
std::vector<MeasuredDesign> read_measured_csv(const std::string& path);

}  // namespace sift::core
