#include "sift/dem/blow_up.hpp"

#include <algorithm>
#include <cstdio>

#include "sift/core/contact_time.hpp"

namespace sift::dem {
namespace {
std::string num(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}
}  // namespace

double blow_up_overlap_limit(double effective_modulus, double reduced_radius, double loading_mass,
                             double declared_speed, double smaller_radius) {
  double limit = kBlowUpOverlapFraction * smaller_radius;
  if (declared_speed > 0 && loading_mass > 0)
    limit = std::max(limit, 1.5 * core::hertz_peak_overlap(effective_modulus, reduced_radius, loading_mass,
                                                           declared_speed));
  return std::min(limit, kBlowUpOverlapCeiling * smaller_radius);
}

double BlowUpFacts::smaller_radius() const {
  return with_deck || kind == Kind::kNonFinite ? radius_i : std::min(radius_i, radius_j);
}

double BlowUpFacts::fraction() const {
  const double r = smaller_radius();
  return r > 0 ? overlap / r : 0.0;
}

std::string BlowUpFacts::describe() const {
  const std::string when = "at t = " + num("%.6g", time_s) + " s (step " + std::to_string(step) + ")";
  const std::string sphere_i =
      "sphere " + std::to_string(id_i) + " (d = " + num("%.4g", 2e3 * radius_i) + " mm)";
  if (kind == Kind::kNonFinite)
    return "the simulation blew up " + when + ": " + sphere_i +
           " has a non-finite position, velocity or spin (the explicit integration diverged)";
  const std::string other =
      with_deck ? "the deck"
                : "sphere " + std::to_string(id_j) + " (d = " + num("%.4g", 2e3 * radius_j) + " mm)";
  return "the simulation blew up " + when + ": " + sphere_i + " and " + other + " overlap by " +
         num("%.4g", 1e3 * overlap) + " mm, " + num("%.3g", 100.0 * fraction()) +
         " % of the smaller radius (the limit for this contact is " +
         num("%.3g", limit > 0 ? 100.0 * limit / smaller_radius() : 100.0 * kBlowUpOverlapFraction) + " %)";
}

}  // namespace sift::dem
