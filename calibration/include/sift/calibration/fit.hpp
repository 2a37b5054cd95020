#pragma once
// Calibration of a process model to passings (DEM runs or measured), jointly over several designs with
// shared parameters: weighted least squares with binomial weights, NLopt global + local search, standard
// errors and t intervals, R^2 / RMSE / AIC, and a leave-one-design-out check.
#include <limits>
#include <string>
#include <vector>

#include "sift/calibration/data_set.hpp"
#include "sift/calibration/discrepancy.hpp"
#include "sift/calibration/domain.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::calibration {

/// Which observations enter the objective. Each is a binomial proportion with its own weight.
struct FitTerms {
  bool overall = true;      // fraction passing per class
  bool along_deck = false;  // passed fraction per deck segment per class (where observed)
  bool p_attempt = false;   // DEM probability per attempt per class (where observed; needs a p law)
  /// DEM attempts per metre per class (where observed with an interval; needs a model whose attempts are
  /// landings, ModelEntry::attempts_per_m), weighted by the interval on the log scale.
  bool attempts_per_m = false;
  /// DEM landings and crossings apart (where the run told them apart; needs a model that does,
  /// ModelEntry::attempt_kinds): each kind's p per attempt, weighted by its interval, and attempts per
  /// metre, on the log scale.
  bool attempt_kinds = false;
};

struct FitOptions {
  FitTerms terms;
  SolverOptions solver;
  double confidence = 0.95;
  bool leave_one_out = true;
  /// Learn the model discrepancy from the leave-one-design-out residuals (needs leave_one_out and at
  /// least three designs; calibration/discrepancy.hpp).
  bool discrepancy = true;
  /// Weight the overall passings by their binomial variance plus the model's own error, a variance s^2
  /// estimated from the fit's residuals by the method of moments and iterated with the weights (`sift fit
  /// --model-error`; docs/models.md, "Calibration"). Without it a near-certain class (99.9 % of 3,000)
  /// outweighs a near-mesh one a hundred times, which a model with an error of its own should not let it.
  bool model_error = false;
};

struct ParameterEstimate {
  process_models::ParameterDescriptor descriptor;
  double value = 0, std_error = 0, ci_low = 0, ci_high = 0;
};

struct ClassComparison {
  double diameter = 0;          // m
  double observed_percent = 0;  // % passing
  double predicted_percent = 0;
};

struct LeaveOneOut {
  std::string design;
  double rmse_percentage_points = 0;  // of % passing per class, held-out design predicted
  std::vector<ClassComparison> classes;
  std::vector<double> parameters;  // fitted without this design
};

struct FitResult {
  std::string model;
  std::vector<ParameterEstimate> parameters;
  FitTerms terms;
  double confidence = 0.95;
  double chi2 = 0;   // weighted sum of squared residuals at the optimum
  double r2 = 0;     // of fraction passing per class (all designs)
  double rmse = 0;   // of fraction passing per class, 0..1
  double aic = 0;    // n ln(chi2 / n) + 2 k
  int n_points = 0;  // informative residuals (structural zeros, e.g. classes >= the aperture, left out)
  int dof = 0;       // n_points - k
  double residual_variance = 0;
  /// The model error's standard deviation on a passed fraction (FitOptions::model_error), 0..1; NaN when
  /// the fit did not estimate one.
  double model_error = std::numeric_limits<double>::quiet_NaN();
  bool identifiable = true;
  int evaluations = 0;
  std::string local_algorithm;
  /// Covariance of the parameters in the working coordinates (ln theta for log-scaled ones), row-major
  /// k x k, scaled by the residual variance; NaN when not identifiable. What prediction bands propagate.
  std::vector<double> working_covariance;
  FitDomain domain;                        // of the calibration data (calibration/domain.hpp)
  std::vector<LeaveOneOut> leave_one_out;  // empty with a single design
  /// The model's error at designs it was not fitted to, from leave_one_out (available() false without).
  Discrepancy discrepancy;
  std::vector<std::vector<ClassComparison>> fitted;  // per design, the fit against its data
};

/// Fit `model` to all designs jointly. Throws core::InputError when the data cannot support the fit
/// (fewer points than parameters, p_attempt requested for a model without a probability law or
/// attempts_per_m for one without an attempt rate, classes of
/// the observation missing from the design's feed).
FitResult fit_model(const process_models::ModelEntry& model, const std::vector<DesignData>& data,
                    const FitOptions& options = {});

/// Per-class comparison of a model with parameters theta against one design's overall passings.
std::vector<ClassComparison> compare(const process_models::ModelEntry& model, std::span<const double> theta,
                                     const DesignData& design);

}  // namespace sift::calibration
