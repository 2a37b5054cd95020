#pragma once
#include <algorithm>
// The geometry and motion of one screen deck: a perforated plate with a periodic lattice of
// rectangular apertures a_x x a_y separated by bars b_x, b_y. X is across the deck (periodic),
// Y along it from the feed end (y = 0) to the discharge end (y = L), Z normal to the deck.
#include <string>

namespace sift::core {

struct ScreenDesign {
  std::string name;                     // label used in reports and fits
  double aperture_x = 3.5e-3;           // a_x, m
  double aperture_y = 3.5e-3;           // a_y, m
  double bar_x = 3.0e-3;                // b_x, m
  double bar_y = 3.0e-3;                // b_y, m
  double length = 0.6;                  // L, m
  double width = 0.065;                 // periodic width, m (a whole number of pitches p_x)
  double thickness = 1.0e-3;            // plate thickness t, m
  double incline_rad = 0.2618;          // deck incline to the horizontal
  double amplitude = 1.0e-3;            // vibration amplitude A, m
  double frequency_hz = 20.0;           // f
  double vibration_angle_rad = 1.5708;  // beta: angle of the stroke to the deck surface (Y-Z plane)

  bool operator==(const ScreenDesign&) const = default;

  double pitch_x() const { return aperture_x + bar_x; }
  double pitch_y() const { return aperture_y + bar_y; }
  /// a_x a_y / ((a_x + b_x)(a_y + b_y)).
  double open_area() const { return aperture_x * aperture_y / (pitch_x() * pitch_y()); }
  double shape_ratio() const { return aperture_y / aperture_x; }
  /// Gaudin's geometric probability of passage (docs/models.md): (a_x - d)(a_y - d) / ((a_x + b_x)(a_y +
  /// b_y)) for d < min(a_x, a_y), else 0 — the chance that the centre of a sphere falling straight down at
  /// a uniform position clears every rim. The one definition of the passage probe and the process models.
  double geometric_probability(double d) const {
    if (!(d < std::min(aperture_x, aperture_y))) return 0.0;
    return (aperture_x - d) * (aperture_y - d) / (pitch_x() * pitch_y());
  }
};

/// The bar that keeps a given open area when one aperture side changes (the reference paper's
/// constant-open-area series): solves a_x a_y / ((a_x + b_x)(a_y + b_y)) = open_area for the bar
/// in the dimension whose aperture is `aperture_changed`, the other pitch being fixed.
double bar_for_open_area(double aperture_changed, double other_pitch, double other_aperture,
                         double open_area);

/// The whole number of pitches nearest `width_wanted` (at least one), times the pitch.
double periodic_width(double width_wanted, double pitch);

}  // namespace sift::core
