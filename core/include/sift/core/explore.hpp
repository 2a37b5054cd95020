#pragma once
// A design space for `sift explore` (docs/user-guide.md, "Choosing the next simulation"): active learning
// that spends a budget of DEM runs where the calibrated model is least sure. The space file that holds one
// is read by the input/output library (sift/io/explore.hpp, which also describes its format).
//
// Bars not given (every grid point; a listed design without bar_x_mm or bar_y_mm) keep the open area
// with bars proportional to their apertures, b_x / a_x = b_y / a_y = 1 / sqrt(open_area) - 1, which gives
// the open area for any a_x, a_y (the reference paper's series: 3 mm bars to 3.5 mm apertures, 6 to 7,
// ...). The width is the whole number of pitches a_x + b_x nearest the case's (core::periodic_width).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sift/core/case.hpp"
#include "sift/core/feed.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::core {

struct ExploreCandidate {
  std::string name;         // "c1", "c2", ... in the order of the file (a grid: a_x outer, a_y inner)
  ScreenDesign design;      // the case's deck with this candidate's apertures, bars and width
  Feed feed;                // the case's (the rate scaled under feed_rate = "per-width")
  std::string case_text;    // the DEM case of this candidate: the template text with its deck (and rate)
  bool bars_given = false;  // both bars from the file (else by the open-area rule)
};

struct ExploreSpace {
  std::string origin;     // the space file, as named
  std::string model;      // not checked here (core does not know the registry): the command checks it
  std::string case_path;  // resolved against the space file's folder
  std::string case_text;  // the template's text with the [run] overrides written in
  Case base;              // parsed from case_text
  std::vector<std::string> data_patterns;  // as written
  std::vector<std::string> data;           // resolved files, patterns expanded (sorted), no repeats
  int budget_runs = 0;
  double target_width_pp = 0;
  std::string criterion = "widest_class_interval";
  std::optional<double> end_time_s, steady_from_s;
  std::optional<std::uint64_t> seed;
  bool feed_per_width = false;
  double open_area = 0;  // for bars not given
  bool open_area_from_case = true;
  bool grid = false;  // candidates from a grid (else a list)
  std::vector<ExploreCandidate> candidates;
};

/// The design of apertures a_x, a_y (m) on the space's case: bars as given, or else by the open-area
/// rule above; width the whole number of pitches nearest the case's.
ScreenDesign explore_design(const ExploreSpace& s, double aperture_x, double aperture_y,
                            std::optional<double> bar_x, std::optional<double> bar_y);

}  // namespace sift::core
