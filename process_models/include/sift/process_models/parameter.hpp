#pragma once
// A model parameter as the user and the optimiser see it: a name, the unit of its value (SI), finite
// bounds (the global stage of a fit needs a box), a default that gives a plausible prediction without a
// fit, and whether the optimiser should move in log space (rates that span decades).
#include <span>
#include <string>
#include <vector>

namespace sift::process_models {

struct ParameterDescriptor {
  std::string name;
  std::string unit;  // SI: "1/m", "rad", "-"
  double lower = 0.0;
  double upper = 1.0;
  double default_value = 0.0;
  std::string description;
  bool log_scale = false;  // scale to [0, 1] in log(value): lower must then be > 0
};

/// Concatenate descriptor lists (a composite model's parameters: probability law first, then attempts).
std::vector<ParameterDescriptor> concat(std::vector<ParameterDescriptor> a,
                                        const std::vector<ParameterDescriptor>& b);

/// The defaults of a descriptor list, in order.
std::vector<double> default_values(std::span<const ParameterDescriptor> descriptors);

/// Throws core::InputError naming the first parameter that is not finite or lies outside its bounds,
/// or a count mismatch.
void check_parameters(std::span<const ParameterDescriptor> descriptors, std::span<const double> values);

}  // namespace sift::process_models
