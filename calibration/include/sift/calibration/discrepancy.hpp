#pragma once
// Model discrepancy: how far a fitted model's predictions stray from the data at designs it was not fitted
// to, learned from its leave-one-design-out residuals, and the total band it gives (docs/models.md,
// "Prediction intervals", "Model discrepancy").
//
// Why: a band from the parameter covariance alone (bands.hpp) says how well the data pin the parameters
// of the model, not whether the model's form is right; where it is wrong the band is narrow and wrong
// (the exploration's 7 x 7 mm deck: DEM 64.8 %, `shape-lanes` 89.4 [88.6, 90.2]). The leave-one-design-out
// check of every fit already measures the error of the model at a design it has not seen; this turns
// those errors into a scale that grows with the distance from the calibration designs.
//
// Method: per quantity (the complementary log-log ln(-ln(1 - P)) of each class's passing P, ln d50, ln Ep),
// the held-out residuals r_i of the leave-one-design-out folds are taken as r_i ~ N(0, sigma(dist_i)^2 +
// noise_i^2), with dist_i the distance of the held-out design from the nearest remaining calibration design
// (domain.hpp, distance_spans; spans of the whole fit's domain), noise_i^2 the counting variance of the
// observed value (binomial, times its dispersion) and sigma(dist)^2 = s0^2 + (s1 dist)^2, i.e. s0 sqrt(1 +
// (dist / l)^2) with l = s0 / s1; s0, s1 >= 0 by maximum likelihood. The total band is then, on the same
// scale, value +- sqrt(h_par^2 + (t_d sigma(dist))^2), h_par the parameter band's half-width (the wider side)
// and t_d the Student-t quantile with (designs - 2) degrees of freedom: the class errors of one design are
// correlated (they share the design), so the designs, not the class points, are the independent evidence on
// sigma.
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "sift/calibration/bands.hpp"
#include "sift/calibration/data_set.hpp"

namespace sift::calibration {

struct FitResult;

/// One held-out residual: the design it belongs to (index of its fold), its distance from the remaining
/// calibration designs (spans), the residual on the quantity's scale and the counting variance of the
/// observation on that scale (0 when unknown).
struct DiscrepancyPoint {
  std::size_t design = 0;
  double distance = 0;
  double residual = 0;
  double noise_variance = 0;
};

/// sigma(dist) = sqrt(s0^2 + (s1 dist)^2) on the quantity's scale, with the t quantile its band uses.
struct DiscrepancyScale {
  bool available = false;  // false: too few held-out designs (< 3) or points to estimate it
  double s0 = 0;           // at a calibration design
  double s1 = 0;           // growth per span of distance
  double t = 0;            // Student-t quantile, (designs - 2) degrees of freedom, the fit's level
  int designs = 0, points = 0;
  double sigma(double distance_spans) const;
  /// t sigma(dist): the discrepancy's half-width on the quantity's scale.
  double half_width(double distance_spans) const { return t * sigma(distance_spans); }
};

/// The discrepancy of the three quantities a prediction's total band is put on.
struct Discrepancy {
  /// cll = ln(-ln(1 - P)) of a class's fraction passing P: for P = 1 - (1 - p)^n (and 1 - exp(-k t)) an
  /// error in the attempts (rate) by a factor is one shift on it whatever the class, and the study's
  /// leave-one-design-out residuals are about equal on it across classes (on the logit scale, a class at
  /// 99.8 % predicted at 98.3 % is +2.2 against +-0.35 for the near-size classes: docs/models.md).
  DiscrepancyScale passing;
  DiscrepancyScale d50;  // ln d50
  DiscrepancyScale ep;   // ln Ep
  bool available() const { return passing.available; }
};

/// Maximum-likelihood s0, s1 of the points (a grid in ln s, refined twice); `confidence` sets t.
DiscrepancyScale fit_discrepancy_scale(std::span<const DiscrepancyPoint> points, double confidence);

/// The discrepancy of a fit from its leave_one_out and domain (fit_model calls it; `data` are the designs
/// fitted, in the order of the fit). Unavailable scales where there are too few folds.
Discrepancy fit_discrepancy(const FitResult& fit, const std::vector<DesignData>& data);

/// The total band of one prediction: the parameter band widened by the discrepancy at `distance_spans`
/// from the nearest calibration design (check_domain). d50 and Ep on the ln scale; a structural 0 or 1 stays
/// a point; along-deck fractions are not widened (the discrepancy is learned on the overall passing only) and
/// keep their parameter bands. Fractions on the cll scale (see Discrepancy::passing). A distance that is not
/// finite (no domain) gives NaN ends: no total band.
PredictionBands total_bands(const PredictionBands& parameter_bands, const Discrepancy& discrepancy,
                            double distance_spans);

/// Writes the partition keys of a total band into `out` (`d50_mm_total_low/high`, `ep_mm_total_low/high`;
/// null where not finite): one spelling for `sift predict` and `sift optimize`.
void add_partition_total_keys(nlohmann::json& out, const PredictionBands& total);

/// The fit file's "discrepancy" object ({passing, d50, ep} each {s0, s1, length_spans, t, designs,
/// points}, scale and method named), and back (core::InputError naming `origin` and the key).
nlohmann::json discrepancy_to_json(const Discrepancy& d);
Discrepancy discrepancy_from_json(const nlohmann::json& j, const std::string& origin);

}  // namespace sift::calibration
