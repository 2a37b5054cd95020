// The candidate designs of a design space; the space file is read by the input/output library
// (docs/architecture.md).
#include "sift/core/explore.hpp"

#include <cmath>

namespace sift::core {

ScreenDesign explore_design(const ExploreSpace& s, double aperture_x, double aperture_y,
                            std::optional<double> bar_x, std::optional<double> bar_y) {
  ScreenDesign d = s.base.design;
  const double f = 1.0 / std::sqrt(s.open_area) - 1.0;
  d.aperture_x = aperture_x;
  d.aperture_y = aperture_y;
  d.bar_x = bar_x.value_or(f * aperture_x);
  d.bar_y = bar_y.value_or(f * aperture_y);
  d.width = periodic_width(s.base.design.width, d.pitch_x());
  // One pitch exactly: the engine requires width >= a_x + b_x without a tolerance, and the width read back
  // from the case text (12 digits) can fall below the sum by a rounding. 1e-9 of a pitch more is still a
  // whole number of pitches to the engine's 1e-6 and changes nothing physical.
  if (d.width < 1.5 * d.pitch_x()) d.width = d.pitch_x() * (1 + 1e-9);
  return d;
}

}  // namespace sift::core
