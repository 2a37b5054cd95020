#include "sift/process_models/registry.hpp"

#include <limits>

#include "sift/core/errors.hpp"
#include "sift/process_models/conveyed_screen.hpp"
#include "sift/process_models/response_surface.hpp"
#include "sift/process_models/screen_models.hpp"

namespace sift::process_models {
namespace {

template <class Model>
ModelEntry whiten_white_entry(std::string description) {
  ModelEntry e{Model::name(),   std::move(description), Model::parameters(),
               &Model::predict, &Model::probability,    &Model::single_particle_probability};
  if constexpr (requires(const core::ScreenDesign& d, const core::Feed& f, std::span<const double> t) {
                  Model::attempts_per_m(d, f, t, 1);
                })
    e.attempts_per_m = &Model::attempts_per_m;
  if constexpr (requires(const core::ScreenDesign& d, const core::Feed& f, std::span<const double> t) {
                  Model::attempt_kinds(d, f, t, 1);
                })
    e.attempt_kinds = &Model::attempt_kinds;
  return e;
}

// A model of passings alone: no p per attempt, no attempt rate (the kinetic models, the response surface).
template <class Model>
ModelEntry passing_entry(std::string description) {
  return {Model::name(), std::move(description), Model::parameters(), &Model::predict, nullptr, nullptr};
}

}  // namespace

double mean_p_per_attempt(const AttemptKindPrediction& k, std::size_t i) {
  const double n = k.landings_per_m[i] + k.crossings_per_m[i];
  return n > 0 ? (k.landings_per_m[i] * k.p_landing[i] + k.crossings_per_m[i] * k.p_crossing[i]) / n
               : std::numeric_limits<double>::quiet_NaN();
}

ModelAttempts model_attempts(const ModelEntry& m, const core::ScreenDesign& design, const core::Feed& feed,
                             std::span<const double> theta, int segments) {
  ModelAttempts a;
  if (m.attempt_kinds) {
    a.kinds = m.attempt_kinds(design, feed, theta, segments);
    const auto& k = *a.kinds;
    for (std::size_t i = 0; i < k.p_landing.size(); ++i) {
      a.attempts_per_m.push_back(k.landings_per_m[i] + k.crossings_per_m[i]);
      a.p_per_attempt.push_back(mean_p_per_attempt(k, i));
    }
  } else if (m.attempts_per_m && m.probability) {
    a.attempts_per_m = m.attempts_per_m(design, feed, theta, segments);
    for (const auto& cl : feed.classes) a.p_per_attempt.push_back(m.probability(design, cl.diameter, theta));
  }
  return a;
}

std::size_t ModelEntry::parameter_index(std::string_view parameter, const std::string& field) const {
  std::string names;
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    if (parameters[k].name == parameter) return k;
    names += (k ? ", " : "") + parameters[k].name;
  }
  // An empty name is shown as "" so that the message still shows a value.
  throw core::InputError(field, parameter.empty() ? std::string("\"\"") : std::string(parameter),
                         "a parameter of " + name + (names.empty() ? " (it has none)" : ": " + names));
}

std::vector<ModelEntry> model_registry() {
  using WwGeoConst = WhitenWhite<GeometricProbability, ConstantAttempts>;
  using WwGeoDepth = WhitenWhite<GeometricProbability, DepthAttempts>;
  using WwExpConst = WhitenWhite<ExponentProbability, ConstantAttempts>;
  using WwExpDepth = WhitenWhite<ExponentProbability, DepthAttempts>;
  using WwAngConst = WhitenWhite<ApproachAngleProbability, ConstantAttempts>;
  using WwAngDepth = WhitenWhite<ApproachAngleProbability, DepthAttempts>;
  using WwShpConst = WhitenWhite<ShapeProbability, ConstantAttempts>;
  using WwShpDepth = WhitenWhite<ShapeProbability, DepthAttempts>;
  using WwBedConst = WhitenWhite<BedDiscrepancy<ShapeProbability>, ConstantAttempts>;
  using WwBedDepth = WhitenWhite<BedDiscrepancy<ShapeProbability>, DepthAttempts>;
  using LaneShp = LaneScreen<ShapeProbability, true, true, false>;
  using LaneShpFrail = LaneScreen<ShapeProbability, true, true, true>;
  using LandingLaneShp = LaneScreen<ShapeProbability, false, true, false>;
  using ShpConstFrail = LaneScreen<ShapeProbability, false, false, true>;
  using ShpConveyed = ConveyedScreen<ShapeProbability>;
  const std::string ww = "Whiten & White: P = 1 - (1 - p)^n; ";
  return {
      whiten_white_entry<WwGeoConst>(ww + "geometric (Gaudin) p, constant attempts per metre"),
      whiten_white_entry<WwGeoDepth>(ww + "geometric (Gaudin) p, attempts falling with bed depth"),
      whiten_white_entry<WwExpConst>(ww + "geometric p with a fitted exponent, constant attempts per metre"),
      whiten_white_entry<WwExpDepth>(ww +
                                     "geometric p with a fitted exponent, attempts falling with bed depth"),
      whiten_white_entry<WwAngConst>(ww + "aperture foreshortened by the approach angle, constant attempts"),
      whiten_white_entry<WwAngDepth>(ww + "aperture foreshortened by the approach angle, depth attempts"),
      whiten_white_entry<WwShpConst>(ww + "exponent depending on a_y/a_x (orientation to the flow), constant "
                                          "attempts"),
      whiten_white_entry<WwShpDepth>(ww + "exponent depending on a_y/a_x (orientation to the flow), depth "
                                          "attempts"),
      whiten_white_entry<WwBedConst>(ww + "shape law of single particles (probe) times a bed ratio smooth in "
                                          "d/a (DEM), constant attempts"),
      whiten_white_entry<WwBedDepth>(ww + "shape law of single particles (probe) times a bed ratio smooth in "
                                          "d/a (DEM), depth attempts"),
      whiten_white_entry<LaneShp>("shape law per hole encounter (p / OA), passage only in the lanes over the "
                                  "aperture columns, lateral mixing between lanes (docs/models.md)"),
      whiten_white_entry<LaneShpFrail>("shape-lanes with particle-to-particle spread of the attempt rate "
                                       "(hazard falling with the attempt number)"),
      whiten_white_entry<LandingLaneShp>("shape law per landing (p), passage only in the lanes over the "
                                         "aperture columns, lateral mixing between lanes"),
      whiten_white_entry<ShpConstFrail>("shape-constant with particle-to-particle spread of the attempt "
                                        "rate: P = 1 - (1 + c n q)^(-1/c), q = -ln(1 - p)"),
      whiten_white_entry<ShpConveyed>(
          "shape law per attempt; attempts from the conveyed bed: transport speed "
          "from the stroke and incline, load from the feed rate, attempts per "
          "impact falling with load and size (docs/models.md, operating conditions)"),
      passing_entry<FerraraPreti>("Ferrara-Preti first-order kinetics, crowded and separated bed regimes"),
      passing_entry<SubasingheKelly>("Subasinghe-Kelly: stratification through the bed, then passage"),
      passing_entry<ResponseSurface>(
          "empirical: cloglog of the passing linear in ln OA, ln size factor, slot "
          "ratio, d/d_bar and the operating variables (throw number, incline, "
          "frequency, feed per width, stroke angle), gamma frailty (docs/models.md)"),
  };
}

ModelEntry find_model(std::string_view name) {
  auto models = model_registry();
  std::string names;
  for (auto& m : models) {
    if (m.name == name) return std::move(m);
    names += (names.empty() ? "" : ", ") + m.name;
  }
  throw core::InputError("--model", name.empty() ? std::string("\"\"") : std::string(name),
                         "one of " + names);
}

}  // namespace sift::process_models
