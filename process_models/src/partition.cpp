#include "sift/process_models/partition.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace sift::process_models {

double partition_size(std::span<const double> diameters, std::span<const double> partition, double level) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (diameters.size() != partition.size() || diameters.empty()) return nan;
  if (partition[0] == level) return diameters[0];
  for (std::size_t k = 0; k + 1 < diameters.size(); ++k) {
    const double e0 = partition[k], e1 = partition[k + 1];
    if ((e0 < level && e1 >= level) || (e0 > level && e1 <= level)) {
      const double t = (level - e0) / (e1 - e0);
      return std::exp(std::log(diameters[k]) + t * (std::log(diameters[k + 1]) - std::log(diameters[k])));
    }
  }
  return nan;
}

PartitionSummary summarize_partition(std::span<const double> diameters, std::span<const double> partition) {
  PartitionSummary s;
  s.d50 = partition_size(diameters, partition, 0.50);
  s.d25 = partition_size(diameters, partition, 0.25);
  s.d75 = partition_size(diameters, partition, 0.75);
  s.ep = 0.5 * (s.d75 - s.d25);
  s.imperfection = s.ep / s.d50;
  s.sharpness = s.d25 / s.d75;
  return s;
}

double whiten_partition(double d, double d50c, double alpha, double bypass) {
  const double x = d / d50c;
  // (e^{ax} - 1) / (e^{ax} + e^a - 2), written with expm1 so that small alpha x keeps its digits; for
  // large alpha x divide through by e^{ax} to avoid overflow.
  double f;
  if (alpha * x > 700.0) {
    f = 1.0;
  } else {
    const double num = std::expm1(alpha * x);
    f = num / (num + std::expm1(alpha));
  }
  return bypass + (1.0 - bypass) * f;
}

double plitt_partition(double d, double d50c, double m) {
  return -std::expm1(-std::numbers::ln2 * std::pow(d / d50c, m));
}

}  // namespace sift::process_models
