#pragma once
// A screen model that responds to how the screen is run (docs/models.md, "Operating conditions"): the
// feed rate, the stroke (amplitude, frequency, angle) and the incline act through the bed.
//   - transport: the bed moves along the deck as the point mass of the conveying law (conveying.hpp) with
//     an effective friction rising with the incline, v(y) from its arrival times;
//   - load: the bed's mass per area of deck L(y) = (remaining mass flow / width) / v(y), absolute (kg/m2,
//     the solid depth L / rho_p times the bed's solids fraction gives its depth);
//   - attempts of two kinds (docs/physics.md counts both): a thrown particle attempts when it lands, at
//     the conveying law's impact rate n over v per metre, times an efficiency; while it is on the plate
//     (the share 1 - phi of the time not in flight) it slides over the holes and attempts once per hole
//     crossed, 1 / pitch_y per metre, times a second efficiency. A low throw (Gamma_n near 1) is mostly
//     sliding, a high one mostly landings. Both kinds are cut alike by the load: a loaded bed crowds the
//     deck (the rate divided by 1 + L / L_c, Soldinger's crowded regime) and keeps the coarse on top
//     (times exp(-(g_0 + g L / (L + L_c)) (d/d_mean - 1)), the coarse riding on the fines as in Standish's
//     stratification, and attempting less even in a thin bed, as the DEM's do), d_mean the mass-weighted
//     mean diameter of what is still on the deck;
//   - passage: a landing passes with the law's p on the hole as the landing sees it (foreshortened along
//     the flow by the approach angle, which grows with the incline), its orientation term weighted by the
//     bed's time on the plate 1 - phi (a particle that lands in a long slot slides along it while its bed
//     is on the plate), a sliding particle with the law's full p (a slot along the flow is a long hole to
//     slide into); each class's hazard per metre is the sum over both kinds of -lambda ln(1 - p), the class
//     flows marched down the deck (the load falls as the fines pass).
// Parameters: the law's, then bed_friction, attempts_per_impact, crowding_load, coarse_exclusion,
// sliding_attempts, friction_per_tan_incline, approach_per_incline, size_exclusion, frailty, impact_exponent,
// pressing_load.
#include <algorithm>
#include <array>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/conveying.hpp"
#include "sift/process_models/parameter.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::process_models {

/// The conveyed bed's eight parameters (in this order after the probability law's).
struct BedParameters {
  double friction = 0.25;                  // effective friction of the conveying law at a 15 degree incline
  double attempts_per_impact = 1;          // attempts per deck impact in a thin bed
  double crowding_load = 10;               // L_c, kg/m2
  double coarse_exclusion = 1;             // g
  double sliding_attempts = 1;             // attempts per hole crossed on the plate in a thin bed
  double friction_per_tan_incline = 0.75;  // the effective friction's rise with tan(incline)
  double approach_per_incline = 0.3;       // a landing's approach angle to the deck normal over the incline
  double size_exclusion = 0.5;             // g_0: the coarse attempt less even in a thin bed
  double frailty = 0;                      // c: variance of each particle's factor on its p per attempt
  double impact_exponent = 0;              // e: a landing's p x (closing speed / 0.3 m/s)^-e
  double pressing_load = 1000;             // L_p, kg/m2: the law's exponent k e^(-L / L_p) under a load L
};

/// A landing's p relative to the law's on the hole it sees: (u / u_ref)^-e, u the conveying law's closing
/// speed at landing (ConveyingPath::impact_speed_m_s) and u_ref = 0.3 m/s, the middle of the
/// operating-space study's range (docs/models.md, "Operating conditions": a hard landing rebounds off the
/// rim and the bars before it finds the hole, a soft one stays on the plate and rolls into it). 1 where the
/// law never lands (no landings to weight).
double impact_factor(const ConveyingPath& path, const BedParameters& bed);

/// The deck as a landing particle sees it (docs/models.md, "Operating conditions"): a particle that falls
/// onto a deck inclined at alpha approaches it at theta = approach_per_incline x alpha to its normal, so
/// the hole's length along the flow is foreshortened to a_y cos(theta) - t sin(theta) (the plate's
/// thickness t shades the rest) within a pitch p_y cos(theta); across the flow nothing changes. The
/// returned design has those apertures and pitches (an aperture of 0 where the hole is shaded shut).
core::ScreenDesign landing_view(const core::ScreenDesign& design, const BedParameters& bed);

/// The conveying law's effective friction on `design`: friction + friction_per_tan_incline (tan(alpha) -
/// tan(15 deg)), at least 0.01. A bed's speed depends far less on the incline than a point mass of one
/// friction does: the DEM's beds convey as if their friction grew with the incline, 0.77-0.97 tan(alpha)
/// over 5-25 degrees (docs/study-operating-space.md), as a bed that shears and rolls over itself more on
/// a steeper deck.
double effective_friction(const core::ScreenDesign& design, const BedParameters& bed);

/// p per attempt of each kind, per class of the feed.
struct AttemptProbabilities {
  std::vector<double> landing;  // a particle landing on the deck
  std::vector<double> sliding;  // one sliding over a hole
};
/// The p of each kind per class under a bed of load L (kg/m2), written into its second argument (sized to
/// the feed's classes): the march asks for it at every step, as the load falls along the deck.
using ProbabilitiesAtLoad = std::function<void(double load_kg_m2, AttemptProbabilities&)>;

/// The two attempt rates of a thin bed (per metre, before crowding) where the bed moves at v: landings
/// (the path's impacts per second over v, times attempts_per_impact) and holes crossed on the plate (the
/// share 1 - phi of the time not in flight over the pitch along the flow, times sliding_attempts).
struct AttemptRates {
  double landing = 0, sliding = 0;
};
AttemptRates thin_bed_attempt_rates(const core::ScreenDesign& design, const BedParameters& bed, double v,
                                    const ConveyingPath& path);

/// The conveying law's path over the whole deck (its arrival at design.length): the bed's mean speed and
/// the motion's impacts, slip and landing angle, for the deck-level quantities below.
ConveyingPath deck_path(const core::ScreenDesign& design, const BedParameters& bed);

/// p per attempt averaged over the attempts of a thin bed on `design` (landings and crossings weighted by
/// their rates at the bed's mean speed over the deck, `path` = deck_path()): what a DEM run's p per
/// attempt measures.
double mean_attempt_probability(const core::ScreenDesign& design, const BedParameters& bed,
                                const ConveyingPath& path, double p_landing, double p_sliding);
std::vector<ParameterDescriptor> bed_parameters();

/// What the conveyed bed is at each segment boundary of the deck (the model's own quantities, for `sift
/// predict` and the docs): travelled distance, transport speed, load and attempts per metre per class.
struct ConveyedBed {
  std::vector<double> travelled;   // m from the feed point
  std::vector<double> speed_m_s;   // v at the boundary (the mean over the sub-step ending there)
  std::vector<double> load_kg_m2;  // L
  std::vector<std::vector<double>> attempts_per_m;  // [class][boundary]
  std::vector<double> cumulative;                   // passed fraction [class * (S + 1) + boundary]
  /// Per class, attempts per metre over the deck its particles travel: the integral of lambda_i S_i over
  /// that of S_i (S_i the fraction still on the deck), what a DEM run's attempts_per_m measures.
  std::vector<double> mean_attempts_per_m;
  /// The same for each kind of attempt: landings, and holes crossed on the plate (they add up to
  /// mean_attempts_per_m).
  std::vector<double> mean_landings_per_m, mean_crossings_per_m;
  /// Per class, each kind's p per attempt as a DEM run measures it: its passes over its attempts along
  /// the deck, the p at each step's load weighted by the step's attempts, and with a frailty by the
  /// survivors' mean factor (below the p of a particle of mean frailty: those left pass less).
  std::vector<double> mean_p_landing, mean_p_crossing;
};

/// The conveying law's path at the march's positions (`at`, m travelled from the feed point: a few
/// sub-steps between neighbouring segment boundaries).
struct MarchPath {
  std::vector<double> at;
  ConveyingPath path;
};
MarchPath march_path(const core::ScreenDesign& design, const core::Feed& feed, const BedParameters& bed,
                     int segments);

/// Marches the class flows down the deck with p per attempt `p` (one per class of `feed`, per kind) along
/// `march` (= march_path(design, feed, bed, segments)).
ConveyedBed conveyed_bed(const core::ScreenDesign& design, const core::Feed& feed,
                         const AttemptProbabilities& p, const BedParameters& bed, int segments,
                         const MarchPath& march);
/// The same with p that depends on the bed's load (`p_at`, asked at every step of the march).
ConveyedBed conveyed_bed(const core::ScreenDesign& design, const core::Feed& feed,
                         const ProbabilitiesAtLoad& p_at, const BedParameters& bed, int segments,
                         const MarchPath& march);
/// The same along its own march_path().
ConveyedBed conveyed_bed(const core::ScreenDesign& design, const core::Feed& feed,
                         const AttemptProbabilities& p, const BedParameters& bed, int segments);

/// The screen model: Probability gives p per attempt, the bed the attempts.
/// The factor e^(-L / L_p) on the law's exponent under a bed of load L (kg/m2): the bed's weight presses
/// its near-mesh particles through the holes, so that the size factor matters less in a deep bed
/// (docs/models.md, "Operating conditions", item 7).
double pressing_factor(double load_kg_m2, const BedParameters& bed);

/// The most a landing's p can be once its impact factor raises it (the hazard -ln(1 - p) stays finite).
inline constexpr double kMaxLandingP = 0.95;

template <class Probability>
struct ConveyedScreen {
  static constexpr std::size_t kBed = Probability::kParameterCount;
  static constexpr std::size_t kParameterCount = kBed + 11;
  static std::string name() { return std::string(Probability::kName) + "-conveyed"; }
  static std::vector<ParameterDescriptor> parameters() {
    return concat(Probability::parameters(), bed_parameters());
  }
  /// p per attempt as the DEM counts it: landings and crossings together (mean_attempt_probability).
  static double probability(const core::ScreenDesign& s, double d, std::span<const double> params) {
    return thin_bed_probability(s, d, params, true);
  }
  /// One sphere alone on the deck: the same without the impact factor, which is a bed's (its soft landings
  /// roll on into a hole within the attempt, so that a bed's p per attempt may exceed the open area, as
  /// the DEM's fines do at a low throw), as the bed-* models' single-particle law leaves out their bed
  /// ratio.
  static double single_particle_probability(const core::ScreenDesign& s, double d,
                                            std::span<const double> params) {
    return thin_bed_probability(s, d, params, false);
  }
  static double thin_bed_probability(const core::ScreenDesign& s, double d, std::span<const double> params,
                                     bool with_impact) {
    const auto law = params.first(Probability::kParameterCount);
    const BedParameters b = bed(params);
    const ConveyingPath path = deck_path(s, b);
    const double impact = with_impact ? impact_factor(path, b) : 1.0;
    return mean_attempt_probability(
        s, b, path, landing_probability(landing_view(s, b), d, law, 1.0 - path.flight_fraction, impact),
        Probability::probability(s, d, law));
  }
  /// A landing's p: the law on the deck as the landing sees it, its orientation term weighted by the
  /// bed's share of the time on the plate, `on_plate` = 1 - phi (0 where the hole is shut).
  static double landing_probability(const core::ScreenDesign& seen, double d, std::span<const double> law,
                                    double on_plate, double impact = 1.0) {
    return seen.aperture_y > 0
               ? std::min(kMaxLandingP, impact * Probability::oriented_probability(seen, d, law, on_plate))
               : 0.0;
  }
  static BedParameters bed(std::span<const double> params) {
    return {params[kBed],     params[kBed + 1], params[kBed + 2], params[kBed + 3],
            params[kBed + 4], params[kBed + 5], params[kBed + 6], params[kBed + 7],
            params[kBed + 8], params[kBed + 9], params[kBed + 10]};
  }
  static core::PassingResult predict(const core::ScreenDesign& design, const core::Feed& feed,
                                     std::span<const double> params, int segments);
  static std::vector<double> attempts_per_m(const core::ScreenDesign& design, const core::Feed& feed,
                                            std::span<const double> params, int segments) {
    return march(design, feed, params, segments).mean_attempts_per_m;
  }
  /// The conveyed bed with the law's p of each kind at the bed's load along the deck.
  static ConveyedBed march(const core::ScreenDesign& design, const core::Feed& feed,
                           std::span<const double> params, int segments) {
    const BedParameters b = bed(params);
    const MarchPath path = march_path(design, feed, b, segments);
    const ClassLaws laws = class_laws(design, feed, params, path.path);
    const auto p_at = [&](double load, AttemptProbabilities& p) {
      pressed_probabilities(laws, params[0] * pressing_factor(load, b), p);
    };
    return conveyed_bed(design, feed, ProbabilitiesAtLoad(p_at), b, segments, path);
  }
  /// Each kind's p and attempts per metre per class, as the DEM counts them apart.
  static AttemptKindPrediction attempt_kinds(const core::ScreenDesign& design, const core::Feed& feed,
                                             std::span<const double> params, int segments) {
    ConveyedBed c = march(design, feed, params, segments);
    return {std::move(c.mean_p_landing), std::move(c.mean_p_crossing), std::move(c.mean_landings_per_m),
            std::move(c.mean_crossings_per_m)};
  }
  /// p per attempt of each kind per class, the landings' on the bed whose motion is `path`, in a thin bed
  /// (no load pressing).
  static AttemptProbabilities probabilities(const core::ScreenDesign& design, const core::Feed& feed,
                                            std::span<const double> params, const ConveyingPath& path) {
    AttemptProbabilities p;
    fill_probabilities(design, feed, params, path, 0.0, p);
    return p;
  }
  /// The same under a bed of load `load` (kg/m2): the law's exponent (its first parameter) pressed to k
  /// e^(-L / L_p) (docs/models.md, "Operating conditions", item 7).
  static void fill_probabilities(const core::ScreenDesign& design, const core::Feed& feed,
                                 std::span<const double> params, const ConveyingPath& path, double load,
                                 AttemptProbabilities& p) {
    pressed_probabilities(class_laws(design, feed, params, path),
                          params[0] * pressing_factor(load, bed(params)), p);
  }
  /// Each class's law of each kind on one design and bed with the exponent k left open: the march
  /// evaluates them at every step's pressed k with one exponential each.
  struct ClassLaws {
    std::vector<typename Probability::OrientedTerms> landing, sliding;
    double impact = 1.0;  // impact_factor of the landings
  };
  static ClassLaws class_laws(const core::ScreenDesign& design, const core::Feed& feed,
                              std::span<const double> params, const ConveyingPath& path) {
    const auto law = params.first(Probability::kParameterCount);
    const BedParameters b = bed(params);
    const core::ScreenDesign seen = landing_view(design, b);
    ClassLaws c;
    c.impact = impact_factor(path, b);
    for (const auto& cl : feed.classes) {
      // A hole shut to the landing's view (a_y,eff = 0) passes no landing.
      c.landing.push_back(seen.aperture_y > 0 ? Probability::oriented_terms(seen, cl.diameter, law,
                                                                            1.0 - path.flight_fraction)
                                              : typename Probability::OrientedTerms{});
      c.sliding.push_back(Probability::oriented_terms(design, cl.diameter, law, 1.0));
    }
    return c;
  }
  /// Each class's p of each kind at the law's exponent k.
  static void pressed_probabilities(const ClassLaws& c, double k, AttemptProbabilities& p) {
    p.landing.resize(c.landing.size());
    p.sliding.resize(c.sliding.size());
    for (std::size_t i = 0; i < c.landing.size(); ++i) {
      p.landing[i] = std::min(kMaxLandingP, c.impact * c.landing[i].at(k));
      p.sliding[i] = c.sliding[i].at(k);
    }
  }
};

/// The shared part of ConveyedScreen::predict once the bed is marched: the passings it leaves.
core::PassingResult conveyed_result(const core::ScreenDesign& design, const core::Feed& feed, int segments,
                                    const ConveyedBed& bed);

template <class Probability>
core::PassingResult ConveyedScreen<Probability>::predict(const core::ScreenDesign& design,
                                                         const core::Feed& feed,
                                                         std::span<const double> params, int segments) {
  return conveyed_result(design, feed, segments, march(design, feed, params, segments));
}

}  // namespace sift::process_models
