#pragma once
// Bounded nonlinear least squares with NLopt: a derivative-free global stage on the box (the objective of
// a screen model is cheap and often has flat valleys, so a gradient start is not trusted), then a local
// polish of its best points (BOBYQA; optionally also Levenberg-Marquardt on the residuals then BOBYQA). The
// optimiser works on parameters scaled to [0, 1] (linearly, or in log for rates that span decades) so that
// one tolerance fits all. Uncertainties come from the Jacobian at the optimum.
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace sift::calibration {

struct Bound {
  double lower = 0, upper = 1;
  bool log_scale = false;
};

/// Fills the (weighted) residual vector for parameters theta (physical units). Its length must not change.
using ResidualFn = std::function<void(std::span<const double> theta, std::vector<double>& residuals)>;

enum class GlobalAlgorithm { kDirectL, kMlsl, kNone };

struct SolverOptions {
  GlobalAlgorithm global = GlobalAlgorithm::kDirectL;
  int global_evaluations_per_parameter = 150;  // DIRECT-L budget: a few subdivisions per dimension
  int local_max_evaluations = 4000;
  double local_xtol_rel = 1e-9;  // on the scaled parameters
  /// Also polish each point by Levenberg-Marquardt on the residuals, then BOBYQA (least_squares.cpp):
  /// robust in the curved valleys of many correlated parameters on noise-free data; off by default.
  bool levenberg_marquardt = false;
};

struct Solution {
  std::vector<double> theta;
  double ssr = 0;  // sum of squared residuals at theta
  int evaluations = 0;
  std::string local_algorithm;  // which polish produced theta ("LN_BOBYQA", "LN_SBPLX", "Levenberg-Marquardt"
                                // or LM then one of those)
};

/// Minimise sum r^2 over the box from `start` (physical units, clamped into the box).
Solution solve(std::span<const Bound> bounds, const ResidualFn& residuals, std::span<const double> start,
               const SolverOptions& options);

struct Uncertainty {
  std::vector<double> std_error;  // per parameter, physical units; NaN when the Jacobian is rank deficient
  /// In the working coordinate: ln(theta) for log-scaled parameters (a relative error), theta otherwise.
  std::vector<double> working_std_error;
  std::vector<double> covariance;  // physical, row-major k x k, scaled by the residual variance
  /// The same in the working coordinates (ln theta for log-scaled parameters): what prediction bands
  /// propagate, since the model is closer to linear in them.
  std::vector<double> working_covariance;
  double residual_variance = 0;  // ssr / (n - k)
  int informative_points = 0;    // n: residuals that are nonzero or move with some parameter
  int dof = 0;                   // n - k
  bool identifiable = true;
};

/// Covariance s^2 (J^T J)^-1 with J the Jacobian of the residuals in the working coordinates (ln theta
/// for log-scaled parameters; central differences on the scaled parameters, one-sided at a bound), mapped
/// to physical units by the delta method, and s^2 = ssr / (n - k), n counting only informative
/// residuals.
Uncertainty estimate_uncertainty(std::span<const Bound> bounds, const ResidualFn& residuals,
                                 std::span<const double> theta);

/// Two-sided Student-t multiplier for a confidence level (0.95 -> t_{0.975, dof}), from GSL.
double t_multiplier(double confidence, int dof);

}  // namespace sift::calibration
