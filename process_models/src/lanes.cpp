#include "sift/process_models/lanes.hpp"

#include <algorithm>
#include <cmath>

namespace sift::process_models {
namespace {

/// E[exp(mu a y)] over a ~ Gamma(mean 1, variance c): (1 - c mu y)^(-1/c) (mu <= 0), exp(mu y) at c = 0.
double gamma_mix(double mu, double c, double y) {
  const double x = mu * y;  // <= 0
  if (c <= 1e-12) return std::exp(x);
  return std::exp(-std::log1p(-c * x) / c);
}

/// E[a y exp(mu a y)] over the same a: y (1 - c mu y)^(-1/c - 1), the repeated-root term.
double gamma_mix_linear(double mu, double c, double y) {
  const double x = mu * y;
  if (c <= 1e-12) return y * std::exp(x);
  return y * std::exp(-(1.0 / c + 1.0) * std::log1p(-c * x));
}

}  // namespace

LaneGeometry lane_geometry(const core::ScreenDesign& s, double d) {
  LaneGeometry g;
  const double px = s.pitch_x();
  g.passable_fraction = std::clamp((s.aperture_x - d) / px, 0.0, 1.0);
  g.blocked_width = std::max(0.0, s.bar_x + d);
  return g;
}

double frailty_survival(double hazard_per_m, double frailty, double y) {
  if (!(hazard_per_m > 0.0) || !(y > 0.0)) return 1.0;
  if (!std::isfinite(hazard_per_m)) return 0.0;
  return std::clamp(gamma_mix(-hazard_per_m, frailty, y), 0.0, 1.0);
}

double lane_survival(double hazard_per_m, const LaneGeometry& lanes, double diffusivity, double frailty,
                     double y) {
  if (!(hazard_per_m > 0.0) || !(y > 0.0)) return 1.0;
  const double fa = lanes.passable_fraction, fb = 1.0 - fa;
  if (!(fa > 0.0)) return 1.0;  // no passable band: nothing passes
  if (!(fb > 0.0) || !(lanes.blocked_width > 0.0) || !std::isfinite(diffusivity))
    return frailty_survival(hazard_per_m, frailty, y);  // well mixed: no lanes
  if (!std::isfinite(hazard_per_m)) hazard_per_m = 1e300;
  const double h = hazard_per_m / fa;  // hazard in the passable band
  const double kb = 12.0 * diffusivity / (lanes.blocked_width * lanes.blocked_width);
  const double ka = kb * fb / fa;
  // Survival S = [1 1] exp(M y) [f_A, f_B]^T with M = [[-(h + ka), kb], [ka, -kb]]: real eigenvalues
  // mu_2 <= mu_1 <= 0 (trace < 0, determinant h kb >= 0, discriminant >= 0). mu_2 from the quadratic
  // formula, mu_1 = det / mu_2 without cancellation. S = c_1 e^{mu_1 y} + c_2 e^{mu_2 y} with
  // S(0) = 1 and S'(0) = -h f_A = -H (the columns of M sum to -h and 0).
  const double half_tr = -0.5 * (h + ka + kb);
  const double half_gap = 0.5 * (h + ka - kb);
  const double root = std::sqrt(half_gap * half_gap + ka * kb);
  const double mu2 = half_tr - root;
  const double mu1 = mu2 < 0.0 ? h * kb / mu2 : 0.0;
  const double slope = -h * fa;
  double s;
  if (mu1 - mu2 <= 1e-12 * std::abs(mu2)) {
    // Repeated root: S = e^{mu y} (1 + (S'(0) - mu) y), mixed over the frailty term by term.
    s = gamma_mix(mu1, frailty, y) + (slope - mu1) * gamma_mix_linear(mu1, frailty, y);
  } else {
    const double c1 = (slope - mu2) / (mu1 - mu2);
    s = c1 * gamma_mix(mu1, frailty, y) + (1.0 - c1) * gamma_mix(mu2, frailty, y);
  }
  return std::clamp(s, 0.0, 1.0);
}

}  // namespace sift::process_models
