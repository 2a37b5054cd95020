#pragma once
// The partition curve of a screen and the numbers that summarise it. The reference stream is the
// OVERSIZE: E(d) = 1 - fraction passing, the fraction of a class's feed that reports over the deck, so E
// rises with d. Cut sizes are found by linear interpolation of E against ln d between neighbouring
// classes (size classes are usually a geometric series, and partition curves are near-symmetric in ln d).
#include <span>

namespace sift::process_models {

struct PartitionSummary {
  double d50 = 0;           // m, E(d50) = 0.5 (the cut size)
  double d25 = 0, d75 = 0;  // m, E = 0.25 and E = 0.75
  double ep = 0;            // Ecart probable (d75 - d25) / 2, m
  double imperfection = 0;  // Ep / d50, -
  double sharpness = 0;     // d25 / d75, - (1 is a perfect cut)
};

/// Size at which the partition first reaches `level` (ascending d), interpolated in ln d; NaN when the
/// curve never brackets the level within the classes.
double partition_size(std::span<const double> diameters, std::span<const double> partition, double level);

/// d50, d25, d75, Ep, imperfection, sharpness; entries are NaN where a level is not bracketed.
PartitionSummary summarize_partition(std::span<const double> diameters, std::span<const double> partition);

/// Whiten's efficiency curve, here as partition to oversize with a bypass B of fines carried over:
/// E(d) = B + (1 - B) (e^{alpha x} - 1) / (e^{alpha x} + e^{alpha} - 2), x = d / d50c.
/// E(d50c) = B + (1 - B)/2; alpha is the sharpness (large = sharp).
double whiten_partition(double d, double d50c, double alpha, double bypass);

/// Plitt's (Rosin-Rammler type) efficiency curve: E(d) = 1 - exp(-ln 2 (d / d50c)^m).
double plitt_partition(double d, double d50c, double m);

}  // namespace sift::process_models
