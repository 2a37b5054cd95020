#include "sift/dem/blow_up.hpp"

#include <algorithm>
#include <cstdio>

namespace sift::dem {
namespace {
std::string num(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}
}  // namespace

double BlowUpFacts::fraction() const {
  const double r = with_deck || kind == Kind::kNonFinite ? radius_i : std::min(radius_i, radius_j);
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
         " % of the smaller radius (the limit is " + num("%.0f", 100.0 * kBlowUpOverlapFraction) + " %)";
}

}  // namespace sift::dem
