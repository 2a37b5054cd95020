#include "sift/calibration/determination.hpp"

#include <cmath>

namespace sift::calibration {
namespace {

// Fraction of the allowed range (in working coordinates) within which a value counts as at its bound:
// the local optimiser's tolerances are far above it, so a value this close was stopped by the bound.
constexpr double kBoundTolerance = 1e-6;

}  // namespace

Determination assess_parameter(const process_models::ParameterDescriptor& d, double value, double std_error,
                               double ci_low, double ci_high) {
  Determination r;
  const bool log_scale = d.log_scale && d.lower > 0;
  // Working coordinate; NaN for a non-positive number on a log scale (an interval end that cannot be one).
  const auto w = [&](double x) { return log_scale ? (x > 0 ? std::log(x) : std::nan("")) : x; };
  const double range = w(d.upper) - w(d.lower);

  const bool interval = std::isfinite(std_error) && std::isfinite(w(ci_low)) && std::isfinite(w(ci_high));
  if (!interval) r.flags.emplace_back(kFlagNoInterval);
  if (interval && w(ci_high) - w(ci_low) > range) r.flags.emplace_back(kFlagIntervalWiderThanBounds);
  if (std::isfinite(value) && (std::abs(w(value) - w(d.lower)) <= kBoundTolerance * range ||
                               std::abs(w(d.upper) - w(value)) <= kBoundTolerance * range))
    r.flags.emplace_back(kFlagAtBound);
  if (std::isfinite(std_error) && std::isfinite(value) && std_error > std::abs(value))
    r.flags.emplace_back(kFlagStdErrorAboveValue);
  return r;
}

std::string describe_flags(const std::vector<std::string>& flags) {
  std::string s;
  for (const auto& f : flags) {
    std::string words = f;
    for (auto& c : words)
      if (c == '_') c = ' ';
    if (words == "interval wider than bounds") words = "interval wider than the bounds";
    if (words == "std error above value") words = "standard error above the value";
    s += (s.empty() ? "" : ", ") + words;
  }
  return s;
}

}  // namespace sift::calibration
