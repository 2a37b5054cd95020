#pragma once
// Screen design by optimisation (`sift optimize`; docs/models.md, "Design by optimisation"): the aperture
// a_x x a_y, with bars by the goal's rule, that meets a target according to a calibrated process model.
//
// Targets (core::Goal): a cut size d50, or the largest undersize recovery (mass-weighted passing of the
// classes below a cut) with at most a given share of a near-size class misplaced to the undersize.
//
// Method. Along a ray of fixed shape ratio r = a_y / a_x every class's passing rises with the size of the
// aperture, so the target pins the size for each shape: the d50 = target root, or the largest size whose
// misplaced share is within the limit (a scan then bisection to 1e-11 m, which assumes nothing about
// monotonicity beyond the bracket). With one side free that is the whole search. With both free, the shape
// is searched with NLopt (GN_DIRECT_L, then LN_SBPLX from its best point) over ln r: for a d50 target it
// minimises Ep (the sharpest cut among the apertures with that d50), for a recovery target it maximises the
// recovery; shapes at which the target cannot be met carry a penalty that grows with the shortfall. The
// ends of the curve on which the target is met lie on the box's edges, which rays only approach, so the
// four edges are searched too (one side free each), and the best of all is the optimum.
#include <optional>
#include <string>
#include <vector>

#include "sift/calibration/bands.hpp"
#include "sift/calibration/discrepancy.hpp"
#include "sift/calibration/domain.hpp"
#include "sift/core/goal.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::calibration {

/// A fitted model with its parameter covariance, as `sift predict FIT.json` uses it.
struct CalibratedModel {
  process_models::ModelEntry model;
  std::vector<double> theta;
  ParameterCovariance cov;  // empty working: the fit file has none (no intervals)
  std::string fit_path;
  FitDomain domain;         // empty: a fit file written before domains were recorded
  Discrepancy discrepancy;  // unavailable: written before it was learned (no total band)
};

/// Reads a fit file (read_fit_file) with its covariance in the model's parameter order.
CalibratedModel load_calibrated_model(const std::string& fit_path);

/// Mass-weighted fraction passing of the first `classes` classes (the undersize), 0..1.
double undersize_recovery(const core::PassingResult& p, const core::Feed& feed, std::size_t classes);

/// The recovery with its band, by the same delta method as predict_with_bands (logit scale, the fit's t).
Band recovery_band(const CalibratedModel& m, const core::ScreenDesign& design, const core::Feed& feed,
                   int segments, std::size_t classes);

struct OptimizeResult {
  core::ScreenDesign design;  // the optimum, bars and width by the goal's rules
  core::Feed feed;            // the case's (rate scaled under feed_rate = "per-width")
  PredictionBands bands;      // the model's prediction at the optimum with 95 % (the fit's level) bands
  Band target;                // d50 (m) or recovery (fraction) at the optimum, with its band
  Band misplaced;             // recovery target: the near-size class's passing (fraction)
  /// Where the optimum lies against the fit's domain (check_domain); empty without a domain in the fit
  /// file. An optimum outside it is an extrapolation of the model, and says so.
  std::optional<DomainCheck> domain;
  /// The total band at the optimum (parameter + model discrepancy, discrepancy.hpp), with the target's
  /// and the misplaced share's; empty without a discrepancy in the fit file. The recovery's total band is
  /// the recovery with every undersize class at its total band's low (high) end: the discrepancy of one
  /// design moves its classes together (one shift on the cloglog scale), so the ends go together too.
  std::optional<PredictionBands> total;
  Band target_total, misplaced_total;
  bool two_sides = false;  // both sides searched (the shape by NLopt)
  std::string algorithm;   // what searched: NLopt algorithms and the inner root
  int evaluations = 0;     // model predictions made by the search
  double wall_s = 0;
};

/// Finds the optimum. core::InputError (naming goal.d50_mm or goal.max_misplaced_percent, with what the
/// model reaches within the constraints) when no aperture of the feasible box meets the target.
OptimizeResult optimize_design(const core::Goal& goal, const CalibratedModel& model);

}  // namespace sift::calibration
