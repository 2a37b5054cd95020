#include "sift/calibration/efficiency_curve.hpp"

#include <algorithm>
#include <cmath>

#include "sift/calibration/least_squares.hpp"
#include "sift/core/errors.hpp"
#include "sift/process_models/partition.hpp"

namespace sift::calibration {
namespace {

template <class Curve>
EfficiencyCurveFit fit_curve(std::string name, std::vector<std::string> names, std::vector<Bound> bounds,
                             std::vector<double> start, std::span<const double> d, std::span<const double> e,
                             Curve curve) {
  if (d.size() != e.size() || d.size() < bounds.size() + 1)
    throw core::InputError(
        "partition", std::to_string(d.size()) + " classes",
        "more classes than the " + std::to_string(bounds.size()) + " parameters of " + name);
  const ResidualFn rf = [&](std::span<const double> t, std::vector<double>& r) {
    r.resize(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) r[i] = curve(d[i], t) - e[i];
  };
  SolverOptions o;
  o.global_evaluations_per_parameter = 100;  // 2-3 parameters, a smooth sigmoid: a short global stage
  const auto sol = solve(bounds, rf, start, o);
  EfficiencyCurveFit f{std::move(name), std::move(names), sol.theta, std::sqrt(sol.ssr / d.size())};
  return f;
}

}  // namespace

EfficiencyCurveFit fit_whiten(std::span<const double> d, std::span<const double> e) {
  const double lo = *std::min_element(d.begin(), d.end()), hi = *std::max_element(d.begin(), d.end());
  const double d50 = process_models::partition_size(d, e, 0.5);
  const double start = std::isfinite(d50) ? d50 : std::sqrt(lo * hi);
  return fit_curve("whiten", {"d50c_m", "alpha", "bypass"},
                   {{0.5 * lo, 2.0 * hi, true}, {0.1, 200.0, true}, {0.0, 0.99, false}}, {start, 5.0, 0.0}, d,
                   e, [](double x, std::span<const double> t) {
                     return process_models::whiten_partition(x, t[0], t[1], t[2]);
                   });
}

EfficiencyCurveFit fit_plitt(std::span<const double> d, std::span<const double> e) {
  const double lo = *std::min_element(d.begin(), d.end()), hi = *std::max_element(d.begin(), d.end());
  const double d50 = process_models::partition_size(d, e, 0.5);
  const double start = std::isfinite(d50) ? d50 : std::sqrt(lo * hi);
  return fit_curve(
      "plitt", {"d50c_m", "m"}, {{0.5 * lo, 2.0 * hi, true}, {0.1, 200.0, true}}, {start, 5.0}, d, e,
      [](double x, std::span<const double> t) { return process_models::plitt_partition(x, t[0], t[1]); });
}

}  // namespace sift::calibration
