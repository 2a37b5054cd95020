#include "sift/process_models/attempts.hpp"

#include <algorithm>
#include <cmath>

#include "invert_concave.hpp"

namespace sift::process_models {
namespace {

using detail::invert_concave;

}  // namespace

std::vector<ParameterDescriptor> ConstantAttempts::parameters() {
  return {{"attempts_per_m", "1/m", 1.0, 3000.0, 150.0,
           "attempts at an aperture per metre of deck travelled, the same for every class", true}};
}

void ConstantAttempts::attempts(const AttemptsInput& in, std::span<const double> params,
                                std::span<double> n) {
  for (std::size_t k = 0; k < in.positions.size(); ++k) n[k] = params[0] * in.positions[k];
}

std::vector<ParameterDescriptor> DepthAttempts::parameters() {
  return {
      {"attempts_per_m", "1/m", 1.0, 3000.0, 150.0, "attempts per metre once the bed has thinned out", true},
      {"depth_sensitivity", "-", 0.0, 20.0, 1.0,
       "beta: the attempt rate is divided by 1 + beta m, m the fraction of the feed still on the deck",
       false}};
}

void DepthAttempts::attempts(const AttemptsInput& in, std::span<const double> params, std::span<double> n) {
  const double lambda = params[0], beta = params[1];
  const std::size_t nc = in.p.size();
  // The ODE dn/dy = lambda / (1 + beta m(n)) separates: y(n) = (n + beta sum_i w_i G_i(n)) / lambda with
  // G_i(n) = int_0^n (1 - p_i)^s ds = expm1(n l_i) / l_i, l_i = ln(1 - p_i). y(n) is increasing and
  // concave (m falls with n), so each position is inverted exactly by Newton instead of stepping an ODE.
  std::vector<double> l(nc);
  for (std::size_t i = 0; i < nc; ++i) l[i] = std::log1p(-in.p[i]);
  auto y_of = [&](double x) {
    double g = 0.0;
    for (std::size_t i = 0; i < nc; ++i) g += in.w[i] * (l[i] < 0.0 ? std::expm1(x * l[i]) / l[i] : x);
    return (x + beta * g) / lambda;
  };
  auto dy_of = [&](double x) {
    double m = 0.0;
    for (std::size_t i = 0; i < nc; ++i) m += in.w[i] * std::exp(x * l[i]);
    return (1.0 + beta * m) / lambda;
  };
  double wsum = 0.0;
  for (std::size_t i = 0; i < nc; ++i) wsum += in.w[i];
  double prev = 0.0;
  for (std::size_t k = 0; k < in.positions.size(); ++k) {
    const double y = in.positions[k];
    if (y <= 0.0) {
      n[k] = 0.0;
      continue;
    }
    // The rate is at least lambda / (1 + beta sum w), so this start lies below the root (and so does the
    // previous position's root): Newton on a concave function then climbs monotonically.
    const double start = std::max(prev, lambda * y / (1.0 + beta * wsum));
    n[k] = invert_concave(y_of, dy_of, y, start);
    prev = n[k];
  }
}

}  // namespace sift::process_models
