#pragma once
// The list of models the command line knows, built on demand (no global state). Names are systematic:
//   <probability law>-<attempts law> for the Whiten & White structure, probability laws
//     geometric | exponent | approach-angle | shape | bed-shape (the shape law fixed by probe data times
//     a bed discrepancy fixed by DEM passings), attempts laws constant | depth
//     (e.g. geometric-constant, shape-depth);
//   ferrara-preti and subasinghe-kelly for the kinetic models.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/parameter.hpp"

namespace sift::process_models {

using PredictFn = core::PassingResult (*)(const core::ScreenDesign&, const core::Feed&,
                                          std::span<const double>, int segments);
using ProbabilityFn = double (*)(const core::ScreenDesign&, double diameter, std::span<const double>);
/// Attempts per particle per metre of deck, per feed class, as a DEM run measures them: the class's
/// attempts over the deck its particles travelled (sum over particles; docs/physics.md, "Statistics").
using AttemptRateFn = std::vector<double> (*)(const core::ScreenDesign&, const core::Feed&,
                                              std::span<const double>, int segments);

/// Each kind of attempt per feed class, as a DEM run counts them apart (docs/physics.md, "Landings and
/// crossings"): p per landing and per crossing, and landings and crossings per metre of deck travelled.
struct AttemptKindPrediction {
  std::vector<double> p_landing, p_crossing, landings_per_m, crossings_per_m;
};
/// Class i's p per attempt over both kinds, as a DEM run measures it: the kinds' p weighted by their
/// rates (NaN where the class makes no attempt).
double mean_p_per_attempt(const AttemptKindPrediction& k, std::size_t i);

using AttemptKindFn = AttemptKindPrediction (*)(const core::ScreenDesign&, const core::Feed&,
                                                std::span<const double>, int segments);

struct ModelEntry {
  std::string name;
  std::string description;
  std::vector<ParameterDescriptor> parameters;
  PredictFn predict = nullptr;
  ProbabilityFn probability = nullptr;  // p per attempt from the same parameters; null for kinetic models
  /// p per attempt of one sphere alone on the deck (what `sift passage` measures); for most laws the same
  /// as `probability`, for the bed-* laws the law without its bed discrepancy. Null for kinetic models.
  ProbabilityFn single_particle = nullptr;
  /// Attempts per metre per class; null where the model's attempts are not the DEM's landings on the deck
  /// (the lane models count hole encounters, the depth law's rate is relative, kinetic models have none).
  AttemptRateFn attempts_per_m = nullptr;
  /// Landings and crossings apart; null where the model does not tell them apart.
  AttemptKindFn attempt_kinds = nullptr;

  std::vector<double> defaults() const { return default_values(parameters); }
  /// Index of a parameter by name; throws core::InputError naming `field` when there is none.
  std::size_t parameter_index(std::string_view parameter, const std::string& field) const;
};

/// What a model says a DEM run of the design would count, per feed class (the keys of `sift attempts
/// --json`): attempts per metre and p per attempt, and each kind apart where the model tells them apart.
/// Empty vectors for a model without an attempt rate (`attempts_per_m` and `attempt_kinds` null).
struct ModelAttempts {
  std::vector<double> attempts_per_m, p_per_attempt;
  std::optional<AttemptKindPrediction> kinds;
};
ModelAttempts model_attempts(const ModelEntry& m, const core::ScreenDesign& design, const core::Feed& feed,
                             std::span<const double> theta, int segments);

std::vector<ModelEntry> model_registry();

/// The entry called `name`; throws core::InputError("--model", name, <the list of names>) otherwise.
ModelEntry find_model(std::string_view name);

}  // namespace sift::process_models
