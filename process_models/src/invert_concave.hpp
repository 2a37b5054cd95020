#pragma once
// Private to sift_models: the root finder shared by the attempts and screen models.
#include <cmath>

namespace sift::process_models::detail {

/// Solves f(x) = target for an increasing concave f by Newton's method from a start below the root.
/// Concavity keeps every iterate at or below the root, so the sequence rises monotonically onto it: no
/// bracketing is needed and a handful of steps reach round-off.
template <class F, class Fprime>
double invert_concave(F f, Fprime fprime, double target, double x) {
  for (int it = 0; it < 60; ++it) {
    const double step = (target - f(x)) / fprime(x);
    x += step;
    if (std::abs(step) <= 1e-13 * (1.0 + std::abs(x))) break;
  }
  return x;
}

}  // namespace sift::process_models::detail
