#include "sift/process_models/response_surface.hpp"

#include <algorithm>
#include <cmath>

#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/process_models/conveying.hpp"
#include "sift/process_models/lanes.hpp"
#include "sift/process_models/screen_models.hpp"

namespace sift::process_models {
namespace {

using P = ResponseSurface::Parameter;

// The reference screen the variables are measured from: the middle of the operating-space study's box
// (docs/study-operating-space.md), so that k_0, o and b read as the surface's values and slopes there.
constexpr double kReferenceThrow = 2.0;
constexpr double kReferenceFrequencyHz = 20.0;
constexpr double kReferenceFeedKgSM = 2.31;  // the aperture-shape study's feed per metre of width
constexpr double kReferenceInclineDeg = 15.0;
constexpr double kReferenceStrokeDeg = 45.0;

}  // namespace

OperatingDeviation operating_deviation(const core::ScreenDesign& design, const core::Feed& feed) {
  const double throw_number = normal_throw_number(design);
  if (!(throw_number > 0.0) || !std::isfinite(throw_number))
    throw core::InputError("normal throw number of " + design.name +
                               " (vibration.amplitude_mm, frequency_hz, angle_deg; deck.incline_deg)",
                           std::to_string(throw_number),
                           "A omega^2 sin(beta) / (g cos(alpha)) > 0 (response-surface takes its logarithm)");
  const double q = feed.mass_rate_kg_s / design.width;
  if (!(q > 0.0) || !std::isfinite(q))
    throw core::InputError("feed.rate_kg_s / deck.width_mm of " + design.name, std::to_string(q),
                           "a feed rate per width > 0 kg/s/m (response-surface takes its logarithm)");
  return {std::log(throw_number / kReferenceThrow),
          std::tan(design.incline_rad) - std::tan(core::units::from_deg(kReferenceInclineDeg)),
          std::log(design.frequency_hz / kReferenceFrequencyHz), std::log(q / kReferenceFeedKgSM),
          design.vibration_angle_rad - core::units::from_deg(kReferenceStrokeDeg)};
}

std::vector<ParameterDescriptor> ResponseSurface::parameters() {
  // Bounds: wide enough for what the 36 DEM data sets fit (docs/models.md) and narrow enough that the
  // global stage of a fit searches a box it can cover.
  return {
      {"rate_per_m", "1/m", 1.0, 1.0e5, 300.0,
       "n_0: hazard per metre of a class of f = 1, OA = 1, d = d_bar "
       "at the reference operation",
       true},
      {"open_area_exponent", "-", 0.0, 6.0, 1.0, "e: power of the open area", false},
      {"exponent", "-", 0.0, 4.0, 1.0,
       "k_0: power of the size factor (1 - d/a_x)(1 - d/a_y) at the reference", false},
      {"exponent_per_ln_throw", "-", -3.0, 3.0, 0.0, "k_G: change of k per unit ln(Gamma_n / 2)", false},
      {"exponent_per_tan_incline", "-", -8.0, 8.0, 0.0,
       "k_alpha: change of k per unit tan(alpha) - tan 15 deg", false},
      {"exponent_per_ln_feed", "-", -3.0, 3.0, 0.0, "k_q: change of k per unit ln(q / 2.31 kg/s/m)", false},
      {"along_slot", "-", -3.0, 3.0, 0.0, "o_along: ln h per unit ln(a_y / a_x) of a slot along the flow",
       false},
      {"along_slot_per_ln_throw", "-", -3.0, 3.0, 0.0, "change of o_along per unit ln(Gamma_n / 2)", false},
      {"across_slot", "-", -3.0, 3.0, 0.0, "o_across: ln h per unit ln(a_x / a_y) of a slot across the flow",
       false},
      {"across_slot_per_ln_throw", "-", -3.0, 3.0, 0.0, "change of o_across per unit ln(Gamma_n / 2)", false},
      {"size_exclusion", "-", -6.0, 6.0, 0.0,
       "g: ln h per unit d / d_bar - 1 (negative: the coarse ride on top)", false},
      {"size_exclusion_per_ln_feed", "-", -6.0, 6.0, 0.0, "g_q: change of g per unit ln(q / 2.31 kg/s/m)",
       false},
      {"rate_per_ln_throw", "-", -6.0, 6.0, 0.0, "b_G: ln h per unit ln(Gamma_n / 2)", false},
      {"rate_per_tan_incline", "-", -15.0, 15.0, 0.0, "b_alpha: ln h per unit tan(alpha) - tan 15 deg",
       false},
      {"rate_per_ln_frequency", "-", -6.0, 6.0, 0.0, "b_f: ln h per unit ln(f / 20 Hz)", false},
      {"rate_per_ln_feed", "-", -6.0, 6.0, 0.0, "b_q: ln h per unit ln(q / 2.31 kg/s/m)", false},
      {"rate_per_stroke_angle", "1/rad", -6.0, 6.0, 0.0,
       "b_beta: ln h per radian of stroke angle beyond 45 deg", false},
      {"frailty", "-", 0.0, 3.0, 0.2, "c: variance of each particle's factor on its hazard (gamma, mean 1)",
       false},
  };
}

std::vector<double> ResponseSurface::hazard_per_m(const core::ScreenDesign& design, const core::Feed& feed,
                                                  std::span<const double> p) {
  const OperatingDeviation x = operating_deviation(design, feed);
  double mass = 0.0, mean_d = 0.0;
  for (const auto& c : feed.classes) {
    mass += c.mass_fraction;
    mean_d += c.mass_fraction * c.diameter;
  }
  mean_d /= mass;
  const double ax = design.aperture_x, ay = design.aperture_y;
  const double ln_r = std::abs(std::log(ay / ax));
  const double orientation = ay > ax   ? (p[P::kAlong] + p[P::kAlongThrow] * x.log_throw) * ln_r
                             : ax > ay ? (p[P::kAcross] + p[P::kAcrossThrow] * x.log_throw) * ln_r
                                       : 0.0;
  const double k =
      std::max(0.0, p[P::kExponent] + p[P::kExponentThrow] * x.log_throw +
                        p[P::kExponentIncline] * x.tan_incline + p[P::kExponentFeed] * x.log_feed);
  const double size = p[P::kSize] + p[P::kSizeFeed] * x.log_feed;
  const double operation = p[P::kThrow] * x.log_throw + p[P::kIncline] * x.tan_incline +
                           p[P::kFrequency] * x.log_frequency + p[P::kFeed] * x.log_feed +
                           p[P::kStroke] * x.stroke_rad;
  const double base =
      std::log(p[P::kRate]) + p[P::kOpenArea] * std::log(design.open_area()) + orientation + operation;
  std::vector<double> h;
  h.reserve(feed.classes.size());
  for (const auto& c : feed.classes) {
    if (!(c.diameter < std::min(ax, ay))) {
      h.push_back(0.0);  // no hole lets it through
      continue;
    }
    const double f = (1.0 - c.diameter / ax) * (1.0 - c.diameter / ay);
    h.push_back(std::exp(base + k * std::log(f) + size * (c.diameter / mean_d - 1.0)));
  }
  return h;
}

core::PassingResult ResponseSurface::predict(const core::ScreenDesign& design, const core::Feed& feed,
                                             std::span<const double> params, int segments) {
  check_model_input(design, feed, segments);
  const auto h = hazard_per_m(design, feed, params);
  const double frailty = params[P::kFrailty];
  return passing_from_survival(design, feed, segments,
                               [&](std::size_t i, double y) { return frailty_survival(h[i], frailty, y); });
}

}  // namespace sift::process_models
