#pragma once
// Fidelity 1: screen models that turn a design and a feed into passings per size class and along the
// deck. Every model is a stateless value type with parameter descriptors and one predict signature:
//   predict(ScreenDesign, Feed, params, segments) -> PassingResult
// `params` holds the model's parameters in descriptor order; `segments` is the number of equal deck
// segments of the along-deck distribution (the case file's run.segments). Predictions carry no counts.
//
// Distances along the deck are travelled distances from the feed point, the centre of the feed zone:
// nothing passes upstream of it.
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/attempts.hpp"
#include "sift/process_models/bed_discrepancy.hpp"
#include "sift/process_models/parameter.hpp"
#include "sift/process_models/probability.hpp"

namespace sift::process_models {

/// The deck positions a prediction is evaluated at: the S+1 segment boundaries y_k = k L / S and the
/// distance each lies downstream of the feed point (0 upstream of it).
struct DeckGrid {
  std::vector<double> boundary;   // y_k, m
  std::vector<double> travelled;  // max(0, y_k - y_feed), m
};
DeckGrid deck_grid(const core::ScreenDesign& design, const core::Feed& feed, int segments);

/// Checks what every model needs (at least one class, positive diameters, segments >= 1); throws
/// core::InputError naming the offender.
void check_model_input(const core::ScreenDesign& design, const core::Feed& feed, int segments);

/// Builds a PassingResult from the cumulative passed fraction of each class at each boundary
/// (cumulative[i * (S+1) + k], nondecreasing in k, 0 at k = 0).
core::PassingResult assemble_result(const core::ScreenDesign& design, const core::Feed& feed, int segments,
                                    std::span<const double> cumulative);

/// Whiten & White (1977) structure: P(d, y) = 1 - (1 - p(d))^n(y), with p from a probability law and
/// n from an attempts law. Parameters: the probability law's, then the attempts law's.
template <class Probability, class Attempts>
struct WhitenWhite {
  static constexpr std::size_t kParameterCount = Probability::kParameterCount + Attempts::kParameterCount;
  static std::string name() { return std::string(Probability::kName) + "-" + std::string(Attempts::kName); }
  static std::vector<ParameterDescriptor> parameters() {
    return concat(Probability::parameters(), Attempts::parameters());
  }
  static double probability(const core::ScreenDesign& s, double d, std::span<const double> params) {
    return Probability::probability(s, d, params.first(Probability::kParameterCount));
  }
  /// p per attempt of one sphere alone (the passage probe): the law's single-particle form where it
  /// has one (a bed discrepancy), else the same as probability().
  static double single_particle_probability(const core::ScreenDesign& s, double d,
                                            std::span<const double> params) {
    if constexpr (requires { Probability::single_particle(s, d, params); })
      return Probability::single_particle(s, d, params.first(Probability::kParameterCount));
    else
      return probability(s, d, params);
  }
  static core::PassingResult predict(const core::ScreenDesign& design, const core::Feed& feed,
                                     std::span<const double> params, int segments) {
    check_model_input(design, feed, segments);
    const std::size_t nc = feed.classes.size();
    const auto grid = deck_grid(design, feed, segments);
    std::vector<double> p(nc), w(nc);
    for (std::size_t i = 0; i < nc; ++i) {
      p[i] = probability(design, feed.classes[i].diameter, params);
      w[i] = feed.classes[i].mass_fraction;
    }
    std::vector<double> n(grid.travelled.size());
    Attempts::attempts({grid.travelled, p, w}, params.subspan(Probability::kParameterCount), n);
    std::vector<double> cumulative(nc * n.size());
    for (std::size_t i = 0; i < nc; ++i) {
      const double log_fail = std::log1p(-p[i]);  // ln(1 - p): n may be fractional (a mean count)
      for (std::size_t k = 0; k < n.size(); ++k) cumulative[i * n.size() + k] = -std::expm1(n[k] * log_fail);
    }
    return assemble_result(design, feed, segments, cumulative);
  }
};

/// First-order kinetics after Ferrara & Preti (1975) and Ferrara, Preti & Schena (1988), with the
/// crowded and separated regimes. x_i is the fraction of class i still on the deck, m = sum w_i x_i the
/// load relative to the feed, and the rate constant of a class is kappa p_i with p_i the exponent law:
///   crowded (m > phi):    dx_i/dy = -kappa p_i x_i / m     (passage limited by the class's share of the bed)
///   separated (m <= phi): dx_i/dy = -kappa p_i x_i / phi   (independent particles, first order)
/// The two regimes meet continuously at the critical load phi.
struct FerraraPreti {
  static constexpr std::size_t kParameterCount = 3;
  static std::string name() { return "ferrara-preti"; }
  static std::vector<ParameterDescriptor> parameters();
  static core::PassingResult predict(const core::ScreenDesign& design, const core::Feed& feed,
                                     std::span<const double> params, int segments);
};

/// Stratification then passage, the conjugate-rate form of Subasinghe, Schaap & Kelly (1990): a particle
/// first works down through the bed to the deck (rate k_s,i) and only then can pass (rate k_p,i):
///   bed --k_s--> deck layer --k_p--> passed,
///   P_i(y) = 1 - (k_p e^{-k_s y} - k_s e^{-k_p y}) / (k_p - k_s),
/// with k_p,i = kappa p_geometric(d_i) and k_s,i = k_s (a_min / d_i)^q (fines percolate faster).
struct SubasingheKelly {
  static constexpr std::size_t kParameterCount = 3;
  static std::string name() { return "subasinghe-kelly"; }
  static std::vector<ParameterDescriptor> parameters();
  static core::PassingResult predict(const core::ScreenDesign& design, const core::Feed& feed,
                                     std::span<const double> params, int segments);
  /// Passed fraction after travelling y with the two rates (both >= 0), stable when k_p ~ k_s.
  static double passed_fraction(double k_s, double k_p, double y);
};

}  // namespace sift::process_models
