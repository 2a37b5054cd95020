#pragma once
// Measured (lab) passings as CSV, so that they can be fitted exactly like DEM runs; and the same format
// written from a prediction or a DEM run, so that whatever a model reads from a case survives the trip
// (docs/user-guide.md, "Measured data"). One row per design, size class and (optionally) deck segment.
//
// Required columns (the original format, which stays valid as it is):
//   design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,passed
// Optional columns, per design (the same on every row of a design; empty = default):
//   width_mm, thickness_mm, incline_deg, amplitude_mm, frequency_hz, vibration_angle_deg (ScreenDesign
//   defaults), feed_rate_kg_s (0), zone_start_mm (0), zone_length_mm (50)
// and per class (the same on every row of a design and diameter; empty = default):
//   mass_fraction (inferred from the fed counts of spheres, count d^3), leaving (none: the fed count is
//   the binomial trials), dispersion (1)
// Columns are found by their header name, in any order; an unknown or repeated name is an InputError.
//
// `segment` empty: overall passing of the class; 1..S: what passed in deck segment S of equal length,
// counted from the feed end (S is the largest segment of the design; absent segments passed nothing).
// `fed`, `passed` and `leaving` are particle counts (not fractions), non-negative reals: they set the
// binomial weights of a fit, and a noise-free prediction written as counts is fractional.
// Blank lines and lines starting with '#' are skipped. Any malformed entry is a core::InputError whose
// field names the origin, line and column ("lab.csv:7:diameter_mm (column 7)").
#include <string>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::core {

struct MeasuredDesign {
  /// Geometry, plate, incline and vibration from the CSV; ScreenDesign defaults for absent columns.
  ScreenDesign design;
  /// Classes ascending in diameter. Mass fractions from the mass_fraction column, or else inferred from
  /// the fed counts of spheres (count d^3). Rate and feed zone from their columns, or Feed defaults.
  Feed feed;
  int segments = 0;       // 0 when the design has no along-deck rows
  PassingResult passing;  // counts per class; along_deck_fraction has `segments` entries (or none)
};

/// Every column name the parser recognises, the required ten first, in the order the writer uses.
std::vector<std::string> measured_csv_columns();

std::vector<MeasuredDesign> parse_measured_csv(const std::string& text, const std::string& origin = "<csv>");
std::vector<MeasuredDesign> read_measured_csv(const std::string& path);

/// A model prediction (no counts) as if `fed_per_class` particles of every class had been fed: fed_count =
/// fed_per_class, passed_count = fraction_passing x fed_per_class; the design is the prediction's, the
/// feed (mass fractions, rate, zone) the one it was predicted for. Throws InputError for a fed count
/// outside (0, 1e15].
MeasuredDesign measured_from_prediction(const PassingResult& prediction, const Feed& feed,
                                        double fed_per_class);

/// CSV text that parse_measured_csv reads back to the same designs (to the last bit of every count and
/// fraction up to one rounding of mm and degree conversions), with every optional column filled: per class
/// an overall row, then one row per deck segment when along_deck_fraction is non-empty (segment counts =
/// fraction x the binomial trials). Feed classes without an observation are written with fed = 0, so that
/// they stay in the feed. Throws InputError for what the format cannot hold: design names with a comma,
/// quote, line break or surrounding space (or empty, or starting with '#'), classes of the passing not in
/// a non-empty feed, negative or non-finite counts, a fraction passing without counts behind it, segment
/// shares that do not add up to the fraction passing.
std::string format_measured_csv(const std::vector<MeasuredDesign>& designs);
/// format_measured_csv to a file; InputError when it cannot be opened, RuntimeFailure when writing fails.
/// `comments` go first, one "# " line each (the reader skips them): what a reader should know of the
/// numbers, such as a prediction's domain.
void write_measured_csv(const std::string& path, const std::vector<MeasuredDesign>& designs,
                        const std::vector<std::string>& comments = {});

}  // namespace sift::core
