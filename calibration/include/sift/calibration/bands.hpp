#pragma once
// Predictions with intervals: a fitted model's prediction for a design, with 95 % (or the fit's level)
// confidence bands on every class's passing, every along-deck fraction and the partition figures (d50,
// Ep, imperfection), from the fit's parameter covariance (docs/models.md, "Prediction intervals").
//
// Method: first-order propagation (the delta method) in the working coordinates of the fit (ln theta for
// rates, theta otherwise), with central differences of the prediction; a fraction is propagated on the
// logit scale, so its band stays inside (0, 1) and is asymmetric near the ends; the half-width is the
// Student-t quantile of the fit's degrees of freedom times the propagated standard error. The band is on
// the model's expected passing (what the calibrated model says), not on one new noisy run.
#include <span>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::calibration {

struct Band {
  double value = 0, low = 0, high = 0;
};

struct ClassBands {
  Band passing;                  // fraction 0..1
  std::vector<Band> along_deck;  // per segment, fraction of the class's feed
};

struct PredictionBands {
  core::PassingResult prediction;
  std::vector<ClassBands> classes;
  Band d50, ep, imperfection;  // m, m, -; NaN where the partition does not bracket the level
  bool has_bands = false;      // false without a usable covariance: every low = high = value
};

/// The covariance a band needs: working-coordinate covariance (row-major k x k), the t multiplier.
struct ParameterCovariance {
  std::vector<double> working;  // k x k; empty = no bands
  double t = 1.959963984540054;
};

PredictionBands predict_with_bands(const process_models::ModelEntry& model, std::span<const double> theta,
                                   const ParameterCovariance& cov, const core::ScreenDesign& design,
                                   const core::Feed& feed, int segments);

}  // namespace sift::calibration
