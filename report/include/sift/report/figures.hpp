#pragma once
// Figure specifications: what each plot of the report shows, as plain data (series of points with
// optional intervals, axis labels with units, scales), independent of how it is drawn. gnuplot.hpp turns a
// Figure into SVG or PDF; write_csv turns it into the CSV of `--csv DIR`.
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "sift/report/data.hpp"

namespace sift::report {

enum class SeriesKind {
  kPoints,       // markers only
  kErrorBars,    // markers with vertical intervals (y_low, y_high)
  kErrorLines,   // markers with intervals, joined by a line
  kLines,        // a curve
  kLinesPoints,  // markers joined by a line
};

/// One plotted series. Style indices are cycled by the renderer through fixed tables of colours, point
/// types and dash patterns; the figure builder picks them so that every series of a figure differs in
/// marker or dash as well as in colour (the report must read in grey print).
struct Series {
  std::string title;
  SeriesKind kind = SeriesKind::kPoints;
  std::vector<double> x, y;
  std::vector<double> y_low, y_high;  // filled for the error kinds, same length as y
  int color = 0, point = 0, dash = 0;
};

struct Figure {
  std::string id;       // file-name safe, unique in the report: "passing-square"
  std::string section;  // the report section it belongs to
  std::string title;
  std::string caption;           // what is shown, what the intervals are
  std::string x_label, y_label;  // with units
  bool log_x = false, log_y = false;
  /// Axis ranges. build_figures widens them (contain_data) to hold every point, curve and interval end
  /// with a margin, so whatever a builder sets is the least range shown, never a cap.
  std::optional<std::pair<double, double>> x_range, y_range;
  std::vector<double> x_tics;  // explicit major tics (a log axis over less than a decade has too few)
  /// gnuplot key placement: outside the plotting area, so that it never hides a point or a curve.
  std::string key = "outside right top vertical";
  /// A supporting figure (one per design, or the models outside the best few): the page shows it in a
  /// collapsed section after the section's main figures.
  bool detail = false;
  std::vector<Series> series;

  /// True when no series has a single finite point (nothing to draw).
  bool empty() const;
  /// The finite points drawn with a marker (every kind but kLines): what a rendering must show.
  std::size_t marker_count() const;
};

/// Widens `f`'s ranges to contain every finite x, y, y_low and y_high of its series with a margin of
/// `margin` of the span on each side (in log space on a log axis, where only positive values count).
void contain_data(Figure& f, double margin = 0.04);

/// Every figure of the report, in the order they appear (sections in turn, designs in input order).
std::vector<Figure> build_figures(const ReportData& data);

/// The points of a figure as CSV: one row per point, columns series,x,y,y_low,y_high (headed by the axis
/// labels with their units); non-finite values are empty cells.
void write_csv(const Figure& f, std::ostream& out);

/// `text` as a file-name fragment: lower-case letters, digits and '-' only.
std::string slug(const std::string& text);

}  // namespace sift::report
