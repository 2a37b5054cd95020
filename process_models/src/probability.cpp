#include "sift/process_models/probability.hpp"

#include <algorithm>
#include <cmath>

#include "sift/core/errors.hpp"

namespace sift::process_models {
namespace {

/// (1 - d/a_x)(1 - d/a_y), the size factor shared by the geometric family; 0 when d >= min(a).
double size_factor(const core::ScreenDesign& s, double d) {
  if (d >= std::min(s.aperture_x, s.aperture_y)) return 0.0;
  return (1.0 - d / s.aperture_x) * (1.0 - d / s.aperture_y);
}

}  // namespace

std::vector<ParameterDescriptor> concat(std::vector<ParameterDescriptor> a,
                                        const std::vector<ParameterDescriptor>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<double> default_values(std::span<const ParameterDescriptor> descriptors) {
  std::vector<double> v;
  v.reserve(descriptors.size());
  for (const auto& d : descriptors) v.push_back(d.default_value);
  return v;
}

void check_parameters(std::span<const ParameterDescriptor> descriptors, std::span<const double> values) {
  if (values.size() != descriptors.size()) {
    throw core::InputError("parameters", std::to_string(values.size()) + " values",
                           std::to_string(descriptors.size()) + " values");
  }
  for (std::size_t k = 0; k < values.size(); ++k) {
    const auto& d = descriptors[k];
    if (!std::isfinite(values[k]) || values[k] < d.lower || values[k] > d.upper) {
      throw core::InputError(d.name, std::to_string(values[k]),
                             "[" + std::to_string(d.lower) + ", " + std::to_string(d.upper) + "] " + d.unit);
    }
  }
}

double GeometricProbability::probability(const core::ScreenDesign& s, double d, std::span<const double>) {
  return s.geometric_probability(d);
}

std::vector<ParameterDescriptor> ExponentProbability::parameters() {
  return {{"exponent", "-", 0.2, 6.0, 1.0,
           "exponent n of the size factor (1 - d/a_x)(1 - d/a_y); 1 is the geometric law", false}};
}

double ExponentProbability::probability(const core::ScreenDesign& s, double d,
                                        std::span<const double> params) {
  const double f = size_factor(s, d);
  if (f <= 0.0) return 0.0;
  return s.open_area() * std::pow(f, params[0]);
}

std::vector<ParameterDescriptor> ApproachAngleProbability::parameters() {
  return {{"approach_angle", "rad", 0.0, 1.3, 0.3,
           "mean angle of the approach path to the deck normal in the flow (Y-Z) plane", false}};
}

double ApproachAngleProbability::effective_aperture_y(const core::ScreenDesign& s, double theta) {
  return s.aperture_y * std::cos(theta) - s.thickness * std::sin(theta);
}

double ApproachAngleProbability::probability(const core::ScreenDesign& s, double d,
                                             std::span<const double> params) {
  const double theta = params[0];
  const double ay = effective_aperture_y(s, theta);
  if (d >= std::min(s.aperture_x, ay)) return 0.0;
  return (s.aperture_x - d) * (ay - d) / (s.pitch_x() * s.pitch_y() * std::cos(theta));
}

std::vector<ParameterDescriptor> ShapeProbability::parameters() {
  return {{"exponent", "-", 0.2, 6.0, 1.0, "exponent k of the size factor for a square aperture (a_y = a_x)",
           false},
          {"shape_sensitivity", "-", -3.0, 3.0, 0.0,
           "s in k (a_y/a_x)^-s: > 0 favours slots along the flow, < 0 slots across it", false}};
}

double ShapeProbability::probability(const core::ScreenDesign& s, double d, std::span<const double> params) {
  return oriented_probability(s, d, params, 1.0);
}

double ShapeProbability::oriented_probability(const core::ScreenDesign& s, double d,
                                              std::span<const double> params, double weight) {
  return oriented_terms(s, d, params, weight).at(params[0]);
}

ShapeProbability::OrientedTerms ShapeProbability::oriented_terms(const core::ScreenDesign& s, double d,
                                                                 std::span<const double> params,
                                                                 double weight) {
  const double f = size_factor(s, d);
  if (f <= 0.0) return {};
  return {s.open_area(), std::log(f), std::pow(s.shape_ratio(), -params[1] * weight)};
}

}  // namespace sift::process_models
