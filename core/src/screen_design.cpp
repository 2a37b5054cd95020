#include "sift/core/screen_design.hpp"

#include <algorithm>
#include <cmath>

namespace sift::core {

double bar_for_open_area(double aperture_changed, double other_pitch, double other_aperture,
                         double open_area) {
  // a c * o_a / (p_c * o_p) = phi  =>  p_c = a_c o_a / (phi o_p)
  const double pitch = aperture_changed * other_aperture / (open_area * other_pitch);
  return pitch - aperture_changed;
}

double periodic_width(double width_wanted, double pitch) {
  const double n = std::max(1.0, std::round(width_wanted / pitch));
  return n * pitch;
}

}  // namespace sift::core
