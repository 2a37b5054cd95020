#pragma once
// SI inside. Files and flags carry non-SI units in their names (aperture_x_mm); these helpers convert
// at the boundary and nowhere else.
#include <numbers>

namespace sift::core::units {

inline constexpr double kMm = 1e-3;  // metres per millimetre
inline constexpr double kDeg = std::numbers::pi / 180.0;
inline constexpr double kGravity = 9.81;  // m/s^2, standard value used throughout the reference study

constexpr double from_mm(double mm) {
  return mm * kMm;
}
constexpr double to_mm(double m) {
  return m / kMm;
}
constexpr double from_deg(double deg) {
  return deg * kDeg;
}
constexpr double to_deg(double rad) {
  return rad / kDeg;
}

}  // namespace sift::core::units
