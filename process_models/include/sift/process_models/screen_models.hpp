#pragma once
// Fidelity 1: screen models that turn a design and a feed into passings per size class and along the
// deck. Every model is a stateless value type with parameter descriptors and one predict signature:
//   predict(ScreenDesign, Feed, params, segments) -> PassingResult
// `params` holds the model's parameters in descriptor order; `segments` is the number of equal deck
// segments of the along-deck distribution (the case file's run.segments). Predictions carry no counts.
//
// Distances along the deck are travelled distances from the feed point, the centre of the feed zone:
// nothing passes upstream of it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/attempts.hpp"
#include "sift/process_models/bed_discrepancy.hpp"
#include "sift/process_models/lanes.hpp"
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

/// The passings of classes whose survival after travelling y from the feed point is survival(i, y)
/// (nonincreasing in y), evaluated at the grid's boundaries.
template <class Survival>
core::PassingResult passing_from_survival(const core::ScreenDesign& design, const core::Feed& feed,
                                          int segments, Survival&& survival) {
  const std::size_t nc = feed.classes.size();
  const auto grid = deck_grid(design, feed, segments);
  const std::size_t nb = grid.travelled.size();
  std::vector<double> cumulative(nc * nb);
  for (std::size_t i = 0; i < nc; ++i) {
    double prev = 0.0;
    for (std::size_t k = 0; k < nb; ++k) {
      // Survival falls with y analytically; the max keeps rounding from making a segment negative.
      prev = std::max(prev, 1.0 - survival(i, grid.travelled[k]));
      cumulative[i * nb + k] = prev;
    }
  }
  return assemble_result(design, feed, segments, cumulative);
}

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
  /// With constant attempts every class attempts lambda times per metre wherever it is.
  static std::vector<double> attempts_per_m(const core::ScreenDesign&, const core::Feed& feed,
                                            std::span<const double> params,
                                            int) requires std::is_same_v<Attempts, ConstantAttempts> {
    return std::vector<double>(feed.classes.size(), params[Probability::kParameterCount]);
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

/// Whiten & White with lanes along the flow and/or a hazard falling with the attempt number
/// (process_models/lanes.hpp; docs/models.md, "Lanes along the flow"). P(d, y) = 1 - S(y) with
///   kEncounter: attempts are hole encounters, each passing with p_E = p / OA (p the law's per-landing
///               probability, which tends to OA as d -> 0; p_E tends to 1), lambda encounters per metre;
///               otherwise attempts are landings with p, lambda landings per metre, as in WhitenWhite;
///   kLanes:     the deck-averaged hazard H = -lambda ln(1 - p_att) is carried by the passable band, with
///               lateral exchange of diffusivity D between the bands (lane_survival);
///   kFrailty:   each particle's rates scaled by a ~ Gamma(1, c) (c = 0: independent attempts).
/// Without lanes or frailty it is WhitenWhite<Probability, ConstantAttempts> exactly.
/// Parameters: the law's, then attempts_per_m, then lateral_diffusivity (lanes), then frailty.
template <class Probability, bool kEncounter, bool kLanes, bool kFrailty>
struct LaneScreen {
  static_assert(kLanes || !kEncounter, "hole encounters are counted in the lane model only");
  static constexpr std::size_t kAttempts = Probability::kParameterCount;
  static constexpr std::size_t kDiffusivity = kAttempts + 1;
  static constexpr std::size_t kFrailtyIndex = kAttempts + 1 + (kLanes ? 1 : 0);
  static constexpr std::size_t kParameterCount = kFrailtyIndex + (kFrailty ? 1 : 0);
  static std::string name() {
    std::string n(Probability::kName);
    n += kLanes ? (kEncounter ? "-lanes" : "-landing-lanes") : "-constant";
    return kFrailty ? n + "-frailty" : n;
  }
  static std::vector<ParameterDescriptor> parameters() {
    std::vector<ParameterDescriptor> extra = {
        {"attempts_per_m", "1/m", 1.0, 3000.0, 50.0,
         kEncounter ? "hole encounters per metre travelled, averaged across the deck's lanes"
                    : "attempts per metre travelled, averaged across the deck's lanes",
         true}};
    if (kLanes) {
      extra.push_back(
          {"lateral_diffusivity", "m", 1e-8, 0.1, 1e-4,
           "D: diffusivity across the flow per metre travelled (m^2/m: the variance grows by 2 D per "
           "metre); large = lanes mixed, Whiten & White",
           true});
    }
    if (kFrailty) {
      extra.push_back({"frailty", "-", 0.0, 20.0, 0.1,
                       "c: variance of a particle's attempt rate over its mean (Gamma); 0 = independent "
                       "attempts, > 0 = hazard falling with the attempt number",
                       false});
    }
    return concat(Probability::parameters(), extra);
  }
  /// The law's per-landing probability (the same contract as every law: 0 when the sphere does not fit,
  /// tending to OA as d -> 0); the encounter model uses p / OA per hole.
  static double probability(const core::ScreenDesign& s, double d, std::span<const double> params) {
    return Probability::probability(s, d, params.first(Probability::kParameterCount));
  }
  static double single_particle_probability(const core::ScreenDesign& s, double d,
                                            std::span<const double> params) {
    return probability(s, d, params);
  }
  /// Deck-averaged hazard per metre, H = -lambda ln(1 - p_att).
  static double hazard_per_m(const core::ScreenDesign& s, double d, std::span<const double> params) {
    double p = probability(s, d, params);
    if (!(p > 0.0)) return 0.0;
    if (kEncounter) p = std::min(1.0 - 1e-12, p / s.open_area());
    return -params[kAttempts] * std::log1p(-p);
  }
  static core::PassingResult predict(const core::ScreenDesign& design, const core::Feed& feed,
                                     std::span<const double> params, int segments) {
    check_model_input(design, feed, segments);
    const double frailty = kFrailty ? params[kFrailtyIndex] : 0.0;
    std::vector<double> h;
    std::vector<LaneGeometry> lanes;
    for (const auto& c : feed.classes) {
      h.push_back(hazard_per_m(design, c.diameter, params));
      lanes.push_back(lane_geometry(design, c.diameter));
    }
    return passing_from_survival(design, feed, segments, [&](std::size_t i, double y) {
      return kLanes ? lane_survival(h[i], lanes[i], params[kDiffusivity], frailty, y)
                    : frailty_survival(h[i], frailty, y);
    });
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
