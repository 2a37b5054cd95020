#pragma once
// Where a fit stands: the domain of its calibration data, and where a prediction lies against it
// (docs/models.md, "Domain of a fit"). A process model fitted to seven decks at one feed, one stroke and
// one incline knows nothing of another feed; inside its data it interpolates, outside it extrapolates,
// and a variable it has no term for gives the same number whatever its value. A prediction says which.
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "sift/calibration/data_set.hpp"
#include "sift/core/feed.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::calibration {

/// One design or operating variable, in the unit of the case file (`deck.aperture_x_mm`), over the
/// calibration designs.
struct DomainVariable {
  std::string name;  // "deck.aperture_x_mm", ..., "feed.rate_per_width_kg_s_m"
  std::string unit;
  double min = 0, max = 0;
  std::vector<double> values;  // per calibration design, in design order
  /// Whether the model's prediction responds to it (measured by perturbing it: a model with no term for
  /// a variable predicts the same whatever its value, and then cannot extrapolate in it at all).
  bool represented = false;
};

struct FitDomain {
  std::vector<std::string> designs;  // calibration designs, in order
  std::vector<DomainVariable> variables;
  /// d / min(a_x, a_y) over the passable classes (d below the smaller aperture side) of every design.
  double d_over_a_min = 0, d_over_a_max = 0;
  bool empty() const { return designs.empty(); }
};

/// The variables of one design and its feed, in their file units, in the domain's fixed order.
std::vector<std::pair<std::string, double>> domain_point(const core::ScreenDesign& design,
                                                         const core::Feed& feed);
/// The unit of each variable of domain_point, in the same order.
std::vector<std::string> domain_units();

/// Whether `model` at `theta` responds to each variable of domain_point around (design, feed): the
/// prediction per class (overall and along the deck) moves by more than 1e-12 when the variable moves by
/// 5 % (or by 1 of its unit from 0).
std::vector<bool> represented_variables(const process_models::ModelEntry& model,
                                        std::span<const double> theta, const core::ScreenDesign& design,
                                        const core::Feed& feed, int segments);

/// The domain of the calibration data of a fit of `model` at `theta` (represented from the first design).
FitDomain fit_domain(const process_models::ModelEntry& model, std::span<const double> theta,
                     const std::vector<DesignData>& data);

/// One variable of a prediction that is not inside: "outside" (beyond the range; `excess` is value - max
/// above it, value - min below it, in the unit; `excess_spans` the same over max - min, infinite where
/// the data did not vary it) or "not_represented" (the model has no term for it and its value differs
/// from every calibration design's).
struct VariableCheck {
  std::string name, unit, status;
  double value = 0, min = 0, max = 0, excess = 0, excess_spans = 0;
};

struct ClassCheck {
  double diameter = 0;  // m
  double d_over_a = 0;  // d / min(a_x, a_y)
  bool passable = false;
  bool inside = true;  // a passable class whose d/a lies in the calibration's range (not passable: true)
};

struct DomainCheck {
  /// "inside", "outside" (some variable or passable class beyond the data) or "not_represented" (some
  /// variable the model has no term for differs from the data: the prediction does not answer for it).
  std::string status = "inside";
  std::vector<VariableCheck> variables;  // only those not inside
  std::vector<ClassCheck> classes;
  /// Distance to the nearest calibration design over the variables the data varied, each in units of
  /// its span (max - min): 0 on a calibration design, 1 one whole span away.
  double distance_spans = 0;
};

/// Distance of `point` (domain_point) from the nearest calibration design of `domain`, over the variables
/// the data varied by more than 1 % of their size, each in units of its span (max - min); design `skip`
/// (an index into domain.designs) and its replicates (the same name at the same point: seeds, repeats) left
/// out, which gives a held-out design's distance from the others.
/// NaN for an empty domain (or no design left), 0 when no variable was varied.
double nearest_design_spans(const FitDomain& domain, const std::vector<std::pair<std::string, double>>& point,
                            std::size_t skip = static_cast<std::size_t>(-1));

/// The point of calibration design `j` of `domain` (its recorded values), as domain_point gives it.
std::vector<std::pair<std::string, double>> design_point(const FitDomain& domain, std::size_t j);

/// Where (design, feed) lies against `domain` for `model` at `theta` (a variable the fit found represented
/// stays so; for the others, represented is measured here, around this design).
DomainCheck check_domain(const FitDomain& domain, const process_models::ModelEntry& model,
                         std::span<const double> theta, const core::ScreenDesign& design,
                         const core::Feed& feed, int segments);

/// The fit file's "domain" object, and back (core::InputError naming `origin` and the key).
nlohmann::json domain_to_json(const FitDomain& domain);
FitDomain domain_from_json(const nlohmann::json& j, const std::string& origin);
/// A prediction's "domain" object (keys status, distance_spans, variables [...]); per class, the
/// caller adds d_over_a and in_domain.
nlohmann::json domain_check_json(const DomainCheck& check);
/// One line for a reader: "inside the calibration domain (0.12 spans from the nearest design)", or the
/// variables outside and not represented, with by how much.
std::string describe_domain(const DomainCheck& check);

}  // namespace sift::calibration
