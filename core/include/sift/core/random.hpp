#pragma once
// Random variates that are the same on every platform. std::mt19937_64's output is fixed by the C++
// standard, but std::uniform_real_distribution and std::discrete_distribution are not (each standard
// library draws them its own way), so a seed would name different feeds and probe trials on libstdc++
// and libc++. Everything sift draws goes through these functions instead.
#include <cstdint>
#include <random>
#include <span>

namespace sift::core {

/// Uniform in [0, 1) from the top 53 bits of one draw.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Index k with probability weights[k] / sum(weights), by inversion of the cumulative sum (one draw).
/// Weights must be >= 0 with a positive sum; the last index with a positive weight absorbs rounding.
inline std::size_t pick_weighted(std::span<const double> weights, std::mt19937_64& rng) {
  double total = 0;
  for (double w : weights) total += w;
  const double u = uniform01(rng) * total;
  double acc = 0;
  std::size_t last = 0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (weights[k] <= 0) continue;
    acc += weights[k];
    last = k;
    if (u < acc) return k;
  }
  return last;
}

}  // namespace sift::core
