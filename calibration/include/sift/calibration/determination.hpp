#pragma once
// Whether the data determine a fitted parameter. A least-squares interval is a local, linear statement:
// where the objective is flat along a parameter, or the optimum sits on a bound, the interval is not an
// uncertainty but an artefact (docs/models.md, "Parameters the data do not determine"). Such a parameter
// is flagged wherever it is shown (`sift fit`, the fit file, the report), so that it is never read as a
// result. One rule for all of them: the report applies it to old fit files too.
#include <string>
#include <vector>

#include "sift/process_models/parameter.hpp"

namespace sift::calibration {

/// The reasons, as the fit file and `sift fit --json` spell them (key "flags" per parameter).
inline constexpr const char* kFlagNoInterval = "no_interval";  // no standard error (singular Jacobian)
inline constexpr const char* kFlagIntervalWiderThanBounds = "interval_wider_than_bounds";
inline constexpr const char* kFlagAtBound = "at_bound";
inline constexpr const char* kFlagStdErrorAboveValue = "std_error_above_value";

struct Determination {
  std::vector<std::string> flags;  // empty: determined
  bool determined() const { return flags.empty(); }
};

/// The flags of one estimate. Widths and the distance to a bound are measured in the coordinates the
/// optimiser moves in (ln theta for a log-scaled parameter), where an interval is symmetric:
/// - no_interval: the standard error or an interval end is not finite;
/// - interval_wider_than_bounds: the interval is wider than the whole allowed range;
/// - at_bound: the value lies within 1e-6 of the range from a bound (the optimum is the bound, and a
///   symmetric interval around it is half outside the range);
/// - std_error_above_value: the standard error exceeds the value's magnitude (the sign is not known).
Determination assess_parameter(const process_models::ParameterDescriptor& d, double value, double std_error,
                               double ci_low, double ci_high);

/// The flags joined for a reader: "at bound, interval wider than the bounds"; "" when determined.
std::string describe_flags(const std::vector<std::string>& flags);

}  // namespace sift::calibration
