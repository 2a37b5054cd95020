#pragma once
// Whiten and Plitt efficiency curves fitted to a partition curve (partition to oversize per class), by
// unweighted least squares on E with the same NLopt machinery as the model fits.
#include <span>
#include <string>
#include <vector>

namespace sift::calibration {

struct EfficiencyCurveFit {
  std::string curve;               // "whiten" or "plitt"
  std::vector<std::string> names;  // parameter names, e.g. d50c_m, alpha, bypass
  std::vector<double> values;      // SI (d50c in m)
  double rmse = 0;                 // of E, 0..1
};

/// Whiten: E = B + (1 - B)(e^{a x} - 1)/(e^{a x} + e^a - 2), x = d / d50c; parameters d50c_m, alpha, bypass.
EfficiencyCurveFit fit_whiten(std::span<const double> diameters, std::span<const double> partition);
/// Plitt: E = 1 - exp(-ln2 (d / d50c)^m); parameters d50c_m, m.
EfficiencyCurveFit fit_plitt(std::span<const double> diameters, std::span<const double> partition);

}  // namespace sift::calibration
