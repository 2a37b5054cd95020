#pragma once
// The number of attempts n(y) a particle has made by the time it reaches y along the deck (measured from
// the centre of the feed zone), the second ingredient of the Whiten & White (1977) structure
// P(d, y) = 1 - (1 - p(d))^n(y). Laws are stateless value types like the probability laws.
//
// A law fills n at each requested position, given each class's probability per attempt p_i and feed
// mass fraction w_i (the depth law needs them: the bed thins as the fines pass).
#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "sift/process_models/parameter.hpp"

namespace sift::process_models {

struct AttemptsInput {
  std::span<const double> positions;  // travelled distances from the feed point, m, ascending, >= 0
  std::span<const double> p;          // probability per attempt per class
  std::span<const double> w;          // feed mass fraction per class
};

/// Constant attempts per metre lambda for every class: n(y) = lambda y.
struct ConstantAttempts {
  static constexpr std::string_view kName = "constant";
  static constexpr std::size_t kParameterCount = 1;
  static std::vector<ParameterDescriptor> parameters();
  static void attempts(const AttemptsInput& in, std::span<const double> params, std::span<double> n);
};

/// Attempts that fall with bed depth: dn/dy = lambda / (1 + beta m(y)), where m(y) = sum_i w_i (1-p_i)^n
/// is the mass fraction of the feed still on the deck (a proxy for the bed depth relative to the feed
/// end). beta = 0 is the constant law; a deep bed (m ~ 1 at the feed end) divides the attempt rate by
/// 1 + beta, and it recovers towards lambda as the undersize leaves.
struct DepthAttempts {
  static constexpr std::string_view kName = "depth";
  static constexpr std::size_t kParameterCount = 2;
  static std::vector<ParameterDescriptor> parameters();
  static void attempts(const AttemptsInput& in, std::span<const double> params, std::span<double> n);
};

}  // namespace sift::process_models
