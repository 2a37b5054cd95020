#pragma once
// Fidelity 0: probability that a sphere of diameter d passes a rectangular aperture in one attempt.
// Each law is a stateless value type: its parameter descriptors and a pure function of
// (design, d, parameters). The parameters span holds exactly kParameterCount values, in descriptor order.
//
// All laws give p = 0 for a sphere that cannot fit through the (effective) aperture, tend to the open
// area a_x a_y / (p_x p_y) as d -> 0 (the approach-angle law only when the plate is thin), and fall
// monotonically with d. Y is the flow direction, X is across the deck.
#include <cmath>
#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "sift/core/screen_design.hpp"
#include "sift/process_models/parameter.hpp"

namespace sift::process_models {

/// Gaudin's geometric probability for a rectangular aperture:
/// p = (a_x - d)(a_y - d) / ((a_x + b_x)(a_y + b_y)) for d < min(a_x, a_y), else 0.
struct GeometricProbability {
  static constexpr std::string_view kName = "geometric";
  static constexpr std::size_t kParameterCount = 0;
  static std::vector<ParameterDescriptor> parameters() { return {}; }
  static double probability(const core::ScreenDesign& s, double d, std::span<const double> params);
};

/// The geometric form with a fitted exponent on the size-dependent factor:
/// p = OA [(1 - d/a_x)(1 - d/a_y)]^n. n = 1 is Gaudin; n > 1 models rim collisions and bouncing that
/// make near-mesh particles pass less often than geometry alone says.
struct ExponentProbability {
  static constexpr std::string_view kName = "exponent";
  static constexpr std::size_t kParameterCount = 1;
  static std::vector<ParameterDescriptor> parameters();
  static double probability(const core::ScreenDesign& s, double d, std::span<const double> params);
};

/// A particle that approaches the deck at an angle theta to the deck normal (in the Y-Z plane, the flow
/// plane) sees the aperture foreshortened: its window normal to the path is a_y cos(theta) - t sin(theta)
/// long (the plate thickness t shades the rest) against a pitch p_y cos(theta), while X is unaffected:
/// p = (a_x - d)(a_y,eff - d) / (p_x p_y cos(theta)) for d < min(a_x, a_y,eff).
struct ApproachAngleProbability {
  static constexpr std::string_view kName = "approach-angle";
  static constexpr std::size_t kParameterCount = 1;
  static std::vector<ParameterDescriptor> parameters();
  static double probability(const core::ScreenDesign& s, double d, std::span<const double> params);
  /// The effective along-flow aperture a_y cos(theta) - t sin(theta), m.
  static double effective_aperture_y(const core::ScreenDesign& s, double theta);
};

/// Shape-aware form: the exponent of the size factor depends on the shape ratio r = a_y / a_x, i.e. on
/// how the aperture is oriented to the flow: p = OA [(1 - d/a_x)(1 - d/a_y)]^(k r^-s). With s > 0 slots
/// elongated along the flow (r > 1) pass near-mesh particles more readily than the geometric law says
/// (a particle sliding along Y spends longer over the hole) and slots across the flow (r < 1) less.
struct ShapeProbability {
  static constexpr std::string_view kName = "shape";
  static constexpr std::string_view kBedName = "bed-shape";  // with a bed discrepancy (bed_discrepancy.hpp)
  static constexpr std::size_t kParameterCount = 2;
  static std::vector<ParameterDescriptor> parameters();
  static double probability(const core::ScreenDesign& s, double d, std::span<const double> params);
  /// The law with its orientation term weighted, exponent k r^-(s w): w = 1 is probability(), w = 0 the law
  /// of a particle that falls onto the deck from above and sees the hole's size but not its orientation to
  /// the flow (docs/models.md, "Operating conditions": a landing's w is its bed's share of the time on the
  /// plate, where it slides along the hole it landed in).
  static double oriented_probability(const core::ScreenDesign& s, double d, std::span<const double> params,
                                     double weight);
  /// The same law with its exponent k left open: p = OA f^(k m), m = r^-(s w). A caller that evaluates one
  /// class at many k (a loaded bed presses k along the deck, ConveyedScreen) then pays one exponential a
  /// value instead of two powers.
  struct OrientedTerms {
    double open_area = 0.0;        // OA; 0 where the particle cannot pass (f <= 0)
    double log_size_factor = 0.0;  // ln f
    double multiplier = 1.0;       // m = r^-(s w)
    [[nodiscard]] double at(double k) const {
      return open_area > 0.0 ? open_area * std::exp(k * multiplier * log_size_factor) : 0.0;
    }
  };
  static OrientedTerms oriented_terms(const core::ScreenDesign& s, double d, std::span<const double> params,
                                      double weight);
};

}  // namespace sift::process_models
