#pragma once
// fit.json: what `sift fit` leaves and `sift predict` reads. The document of `sift fit --json` plus the
// data it was fitted to and the sift version, so that a fit can be audited and reproduced.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sift/calibration/bands.hpp"
#include "sift/calibration/data_set.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::calibration {

/// Keys: model, parameters {name: {value, std_error, ci_low, ci_high, unit, lower, upper, determined,
/// flags (calibration/determination.hpp)}}, covariance {names,
/// log_scale, working (k x k rows; ln theta for log-scaled parameters)}, r2, rmse (fraction),
/// rmse_percentage_points, aic, n_points, dof, leave_one_out [{design, rmse_percentage_points, per_class}],
/// domain (calibration/domain.hpp; null without designs), discrepancy (calibration/discrepancy.hpp; null
/// without a leave-one-design-out check of three or more designs),
/// plus terms, confidence, chi2, evaluations. Non-finite numbers are written as null.
nlohmann::json fit_to_json(const FitResult& fit);

/// fit_to_json plus sift_version and data (per design: source, geometry in mm, classes with counts).
/// `fit_path`, where the document will be written: each source that is a file is recorded relative to
/// that file's folder (a fit stays readable when moved with its data; no machine path). Empty: as given.
nlohmann::json fit_file_json(const FitResult& fit, const std::vector<DesignData>& data,
                             const std::string& fit_path = "");

struct FittedModel {
  std::string model;
  std::vector<std::pair<std::string, double>> parameters;  // name -> value (SI)
  /// From "covariance" (fits written since intervals were added; empty before): the working-coordinate
  /// covariance over `covariance_names` (row-major), the fit's degrees of freedom and confidence level.
  std::vector<std::string> covariance_names;
  std::vector<double> working_covariance;
  int dof = 0;
  double confidence = 0.95;
  /// From "domain" (empty for fits written before domains were recorded).
  FitDomain domain;
  /// From "discrepancy" (unavailable for fits written before it was learned: no total band).
  Discrepancy discrepancy;
};

/// Reads the model and parameter values of a fit.json; core::InputError naming the file and key otherwise.
FittedModel parse_fit_json(const std::string& text, const std::string& origin);
FittedModel read_fit_file(const std::string& path);

/// The fit's parameter covariance in `model`'s parameter order with its t multiplier, what prediction
/// bands propagate (calibration/bands.hpp); empty (no bands) for a fit without one or without degrees of
/// freedom. The one reading of it for `sift predict` and the Python package.
ParameterCovariance parameter_covariance(const process_models::ModelEntry& model, const FittedModel& fitted,
                                         const std::string& origin);

/// The parameter vector of `model` in descriptor order from a fitted model (every parameter must be
/// present and within bounds).
std::vector<double> parameter_vector(const process_models::ModelEntry& model, const FittedModel& fitted,
                                     const std::string& origin);

}  // namespace sift::calibration
