#include "sift/calibration/least_squares.hpp"

#include <gsl/gsl_cdf.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>

#include "sift/core/errors.hpp"

namespace sift::calibration {
namespace {

double to_physical(const Bound& b, double u) {
  u = std::clamp(u, 0.0, 1.0);
  if (b.log_scale) return std::exp(std::log(b.lower) + u * (std::log(b.upper) - std::log(b.lower)));
  return b.lower + u * (b.upper - b.lower);
}

double to_scaled(const Bound& b, double x) {
  x = std::clamp(x, b.lower, b.upper);
  if (b.upper == b.lower) return 0.0;
  if (b.log_scale) return (std::log(x) - std::log(b.lower)) / (std::log(b.upper) - std::log(b.lower));
  return (x - b.lower) / (b.upper - b.lower);
}

/// The objective as NLopt sees it, remembering the best point seen: a local method that stops on a
/// round-off error still leaves its best point, whatever exception NLopt raises.
struct Objective {
  std::span<const Bound> bounds;
  const ResidualFn* residuals;
  std::vector<double> theta, r;
  std::vector<double> best_u;
  double best = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  /// While `recording`: the lowest points seen that lie apart from each other (at least kSeparation in
  /// some scaled coordinate), best first, kKeep of them: the global stage's basins, to polish each.
  static constexpr std::size_t kKeep = 4;
  static constexpr double kSeparation = 0.1;
  bool recording = false;
  std::vector<std::pair<double, std::vector<double>>> basins;

  void remember(double f, const std::vector<double>& u) {
    auto near = [&](const std::vector<double>& v) {
      for (std::size_t k = 0; k < u.size(); ++k)
        if (std::abs(u[k] - v[k]) >= kSeparation) return false;
      return true;
    };
    for (auto& [g, v] : basins)
      if (near(v)) {
        if (f < g) {
          g = f;
          v = u;
        }
        std::sort(basins.begin(), basins.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        return;
      }
    if (basins.size() < kKeep || f < basins.back().first) {
      if (basins.size() == kKeep) basins.pop_back();
      basins.emplace_back(f, u);
      std::sort(basins.begin(), basins.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    }
  }

  double operator()(const std::vector<double>& u) {
    ++evaluations;
    for (std::size_t k = 0; k < u.size(); ++k) theta[k] = to_physical(bounds[k], u[k]);
    (*residuals)(theta, r);
    double s = 0;
    for (double x : r) s += x * x;
    if (!std::isfinite(s)) s = std::numeric_limits<double>::max();  // steer away, do not abort the search
    if (recording) remember(s, u);
    if (s < best) {
      best = s;
      best_u = u;
    }
    return s;
  }
  static double call(const std::vector<double>& u, std::vector<double>& /*grad*/, void* self) {
    return (*static_cast<Objective*>(self))(u);
  }
};

bool run_local(nlopt::algorithm algorithm, Objective& obj, const SolverOptions& o, std::vector<double> u) {
  const unsigned n = static_cast<unsigned>(obj.bounds.size());
  nlopt::opt local(algorithm, n);
  local.set_lower_bounds(std::vector<double>(n, 0.0));
  local.set_upper_bounds(std::vector<double>(n, 1.0));
  local.set_min_objective(&Objective::call, &obj);
  local.set_xtol_rel(o.local_xtol_rel);
  local.set_ftol_rel(1e-14);
  local.set_maxeval(o.local_max_evaluations);
  // The initial trust region: a tenth of the box, so that a poor global point can still move far.
  local.set_initial_step(0.1);
  double f = 0;
  try {
    const auto result = local.optimize(u, f);
    return result > 0;
  } catch (const nlopt::roundoff_limited&) {
    return true;  // converged as far as round-off allows: obj.best_u holds the point
  } catch (const std::exception&) {
    return false;
  }
}

/// Levenberg-Marquardt on the residuals themselves, in the scaled box (steps clamped to [0, 1]): a
/// forward-difference Jacobian, the damped normal equations (J^T J + lambda diag(J^T J)) delta = -J^T r,
/// lambda cut after a step that lowers the sum of squares and raised after one that does not. A sum of
/// squares whose parameters trade off along a curved valley (a dozen correlated parameters) stalls a
/// quadratic-model method such as BOBYQA, which sees only the sum; the Gauss-Newton direction follows the
/// valley. Returns its last accepted point (also in obj, if the best seen); stops on no progress, a
/// vanishing step or the budget.
std::vector<double> run_levenberg_marquardt(Objective& obj, std::vector<double> u, int max_evaluations) {
  const auto n = static_cast<Eigen::Index>(u.size());
  auto eval = [&](const std::vector<double>& at, Eigen::VectorXd& r) {
    const double f = obj(at);
    r = Eigen::Map<const Eigen::VectorXd>(obj.r.data(), static_cast<Eigen::Index>(obj.r.size()));
    return f;
  };
  Eigen::VectorXd r, rt;
  double f = eval(u, r);
  if (!std::isfinite(f) || f == std::numeric_limits<double>::max()) return u;
  const int stop_at = obj.evaluations + max_evaluations;
  double lambda = 1e-3;
  constexpr double kStep = 1e-7;  // forward difference on the scaled parameters
  Eigen::MatrixXd jac(r.size(), n);
  while (obj.evaluations + n < stop_at) {
    for (Eigen::Index k = 0; k < n; ++k) {
      std::vector<double> t = u;
      const double h = u[static_cast<std::size_t>(k)] + kStep <= 1.0 ? kStep : -kStep;  // stay in the box
      t[static_cast<std::size_t>(k)] += h;
      eval(t, rt);
      jac.col(k) = (rt - r) / h;
    }
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd g = jac.transpose() * r;
    const double floor = 1e-12 * std::max(jtj.diagonal().maxCoeff(), 1e-300);
    bool stepped = false;
    while (!stepped && lambda < 1e12 && obj.evaluations < stop_at) {
      Eigen::MatrixXd a = jtj;
      for (Eigen::Index k = 0; k < n; ++k) a(k, k) += lambda * std::max(jtj(k, k), floor);
      const Eigen::VectorXd delta = a.ldlt().solve(-g);
      std::vector<double> t = u;
      double moved = 0;
      for (Eigen::Index k = 0; k < n; ++k) {
        auto& x = t[static_cast<std::size_t>(k)];
        const double was = x;
        x = std::clamp(x + delta(k), 0.0, 1.0);
        moved = std::max(moved, std::abs(x - was));
      }
      if (!(moved > 1e-15)) return u;  // no step left to take
      const double ft = eval(t, rt);
      if (ft < f) {
        const bool progress = ft < f * (1 - 1e-12);
        u = std::move(t);
        r = rt;
        f = ft;
        lambda = std::max(lambda / 3, 1e-12);
        stepped = true;
        if (!progress) return u;  // converged to round-off
      } else {
        lambda *= 4;
      }
    }
    if (!stepped) return u;
  }
  return u;
}

}  // namespace

Solution solve(std::span<const Bound> bounds, const ResidualFn& residuals, std::span<const double> start,
               const SolverOptions& options) {
  const std::size_t n = bounds.size();
  for (std::size_t k = 0; k < n; ++k) {
    const auto& b = bounds[k];
    if (!(b.upper > b.lower) || (b.log_scale && !(b.lower > 0)))
      throw core::RuntimeFailure("least squares: parameter " + std::to_string(k) +
                                 " has an empty or invalid box");
  }
  Objective obj{bounds, &residuals, std::vector<double>(n),
                {},     {},         std::numeric_limits<double>::infinity(),
                0,      false,      {}};
  std::vector<double> u0(n);
  for (std::size_t k = 0; k < n; ++k) u0[k] = to_scaled(bounds[k], start[k]);
  Solution sol;
  if (n == 0) {
    obj(u0);
    sol.ssr = obj.best;
    sol.evaluations = 1;
    return sol;
  }
  obj(u0);  // the start is always a candidate
  if (options.global != GlobalAlgorithm::kNone) {
    const int budget = std::max(50, options.global_evaluations_per_parameter * static_cast<int>(n));
    nlopt::opt global(options.global == GlobalAlgorithm::kMlsl ? nlopt::GN_MLSL_LDS : nlopt::GN_DIRECT_L,
                      static_cast<unsigned>(n));
    global.set_lower_bounds(std::vector<double>(n, 0.0));
    global.set_upper_bounds(std::vector<double>(n, 1.0));
    global.set_min_objective(&Objective::call, &obj);
    global.set_maxeval(budget);
    if (options.global == GlobalAlgorithm::kMlsl) {
      nlopt::opt inner(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
      inner.set_xtol_rel(1e-4);  // MLSL only needs basins; the polish below refines the best one
      inner.set_maxeval(200);
      global.set_local_optimizer(inner);
    }
    std::vector<double> u = u0;
    double f = 0;
    obj.recording = true;
    try {
      global.optimize(u, f);
    } catch (const std::exception&) {
      // a global stage that stops early still leaves its best point in obj
    }
    obj.recording = false;
  }
  // Each polish: BOBYQA from its point, and with options.levenberg_marquardt also Levenberg-Marquardt on
  // the residuals followed by BOBYQA from where it ended. BOBYQA models the objective by a quadratic,
  // which suits a sum of squares, but sees only the sum: down the curved valley a dozen correlated
  // parameters make it can stop in a false minimum that depends on the build's rounding (the CSV round
  // trip of shape-conveyed's thirteen parameters ended at a sum of 3e5 on noise-free data in the
  // sanitizer build; with LM, at the truth). LM follows the valley; BOBYQA after it gives the last
  // digits and the box edges LM's clamped steps stall on. Not the default: on the DEM's passings the
  // lower sum LM finds under the data's weights can lead the binomial reweighting (fit.cpp) to a worse
  // fixed point (docs/models.md, "Calibration"). BOBYQA needs n >= 2 in NLopt and can fail on a
  // degenerate model, so the simplex method SBPLX is its fallback.
  auto bobyqa = [&](const std::vector<double>& from, const std::string& first) {
    const double before = obj.best;
    if (n >= 2 && run_local(nlopt::LN_BOBYQA, obj, options, from)) {
      if (obj.best < before) sol.local_algorithm = first + "LN_BOBYQA";
    } else {
      run_local(nlopt::LN_SBPLX, obj, options, obj.best_u);  // from the best point BOBYQA left
      if (obj.best < before) sol.local_algorithm = first + "LN_SBPLX";
    }
  };
  auto polish = [&](const std::vector<double>& start_at) {
    bobyqa(start_at, "");
    if (!options.levenberg_marquardt) return;
    const double before = obj.best;
    const std::vector<double> from = run_levenberg_marquardt(obj, start_at, options.local_max_evaluations);
    if (obj.best < before) sol.local_algorithm = "Levenberg-Marquardt";
    bobyqa(from, "Levenberg-Marquardt, ");
  };
  sol.local_algorithm = "LN_BOBYQA";
  const std::vector<double> global_best = obj.best_u;
  polish(global_best);
  // DIRECT-L's few samples per dimension can leave its best point in a far basin of a box of six or more
  // dimensions (a correlated pair such as a friction and its slope with the incline): the start (the
  // model's defaults, physical values) is polished too, and the better of the two is kept.
  if (options.global != GlobalAlgorithm::kNone && global_best != u0) polish(u0);
  // And the global stage's other basins (up to three more, apart from the best by a tenth of the box in
  // some coordinate): with a dozen parameters the best sample of DIRECT-L is not always in the basin of
  // the best optimum.
  const auto basins = obj.basins;
  for (std::size_t k = 1; k < basins.size(); ++k) polish(basins[k].second);
  sol.theta.resize(n);
  for (std::size_t k = 0; k < n; ++k) sol.theta[k] = to_physical(bounds[k], obj.best_u[k]);
  sol.ssr = obj.best;
  sol.evaluations = obj.evaluations;
  return sol;
}

Uncertainty estimate_uncertainty(std::span<const Bound> bounds, const ResidualFn& residuals,
                                 std::span<const double> theta) {
  const std::size_t k = bounds.size();
  std::vector<double> r0;
  std::vector<double> t(theta.begin(), theta.end());
  residuals(t, r0);
  const std::size_t n = r0.size();
  Uncertainty u;
  double ssr = 0;
  for (double x : r0) ssr += x * x;
  u.std_error.assign(k, std::numeric_limits<double>::quiet_NaN());
  u.working_std_error = u.std_error;
  u.covariance.assign(k * k, std::numeric_limits<double>::quiet_NaN());
  u.working_covariance = u.covariance;
  u.informative_points = static_cast<int>(n);
  if (k == 0) {
    u.dof = static_cast<int>(n);
    u.residual_variance = n > 0 ? ssr / n : std::numeric_limits<double>::quiet_NaN();
    return u;
  }
  Eigen::MatrixXd jac(n, k);
  std::vector<double> rp, rm;
  for (std::size_t j = 0; j < k; ++j) {
    // Step on the scaled parameter: 1e-5 of the box balances truncation (residuals are smooth on that
    // scale) against round-off in residuals of order 1.
    const double uc = to_scaled(bounds[j], theta[j]);
    const double h = 1e-5;
    std::vector<double> tp = t, tm = t;
    if (uc + h <= 1.0) tp[j] = to_physical(bounds[j], uc + h);
    if (uc - h >= 0.0) tm[j] = to_physical(bounds[j], uc - h);
    residuals(tp, rp);
    residuals(tm, rm);
    // Differentiate with respect to the working coordinate (ln theta for log-scaled parameters), in which
    // the residuals are closer to linear and the intervals closer to their nominal coverage.
    const double dx = bounds[j].log_scale ? std::log(tp[j] / tm[j]) : tp[j] - tm[j];
    for (std::size_t i = 0; i < n; ++i)
      jac(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = (rp[i] - rm[i]) / dx;
  }
  // A residual that is exactly zero and does not move with any parameter (a class too coarse for the
  // aperture, which every model passes at exactly 0, observed at 0) carries no information: counting it
  // would inflate the degrees of freedom and shrink s^2 and the intervals.
  int informative = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bool moves = r0[i] != 0.0;
    for (std::size_t j = 0; j < k && !moves; ++j)
      moves = jac(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) != 0.0;
    informative += moves ? 1 : 0;
  }
  u.informative_points = informative;
  u.dof = informative - static_cast<int>(k);
  u.residual_variance = u.dof > 0 ? ssr / u.dof : std::numeric_limits<double>::quiet_NaN();
  if (u.dof <= 0) {
    u.identifiable = false;
    return u;
  }
  const Eigen::MatrixXd jtj = jac.transpose() * jac;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jtj);
  const auto& ev = eig.eigenvalues();
  // Condition limit 1e-12: beyond it the inverse is dominated by finite-difference noise in J.
  if (!(ev.minCoeff() > 1e-12 * ev.maxCoeff()) || !(ev.maxCoeff() > 0)) {
    u.identifiable = false;
    return u;
  }
  const Eigen::MatrixXd cov = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() *
                              eig.eigenvectors().transpose() * u.residual_variance;
  for (std::size_t a = 0; a < k; ++a) {
    // Physical covariance by the delta method: d theta = theta d(ln theta) for log-scaled parameters.
    const double ga = bounds[a].log_scale ? theta[a] : 1.0;
    for (std::size_t b = 0; b < k; ++b) {
      const double gb = bounds[b].log_scale ? theta[b] : 1.0;
      const double w = cov(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
      u.working_covariance[a * k + b] = w;
      u.covariance[a * k + b] = ga * gb * w;
    }
    u.working_std_error[a] = std::sqrt(cov(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a)));
    u.std_error[a] = ga * u.working_std_error[a];
  }
  return u;
}

double t_multiplier(double confidence, int dof) {
  if (dof <= 0 || !(confidence > 0 && confidence < 1)) return std::numeric_limits<double>::quiet_NaN();
  return gsl_cdf_tdist_Pinv(0.5 + 0.5 * confidence, dof);
}

}  // namespace sift::calibration
