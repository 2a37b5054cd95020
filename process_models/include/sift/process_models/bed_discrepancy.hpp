#pragma once
// The fidelity discrepancy between the single-particle probe and the full DEM (docs/models.md,
// "Multi-fidelity calibration"). A probability law `Law` describes one sphere alone on the vibrating
// deck (what `sift passage` measures, cheap at any aperture shape). In a bed, a sphere's attempts are
// made under and among others: it is pushed into holes by the load above, shielded by neighbours, and
// arrives slower; its probability per attempt is the single-particle one times a bed ratio
//   p_bed(d) = min(1, rho0 exp(rho1 (d / a_min - 1/2)) p_single(d)),
// a smooth function of the relative size d / a_min (a_min the smaller aperture side), centred at
// d = a_min / 2 so that rho0 and rho1 are not correlated by construction. rho0 = 1, rho1 = 0: the bed
// passes like single particles. The law's own parameters are fixed by probe data, rho0 and rho1 by the
// DEM passings.
#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sift/core/screen_design.hpp"
#include "sift/process_models/parameter.hpp"

namespace sift::process_models {

template <class Law>
struct BedDiscrepancy {
  static constexpr std::size_t kParameterCount = Law::kParameterCount + 2;
  static constexpr std::string_view kName = Law::kBedName;
  static std::vector<ParameterDescriptor> parameters() {
    return concat(
        Law::parameters(),
        {{"bed_ratio", "-", 0.02, 50.0, 1.0,
          "rho0: bed p per attempt over the single-particle p at d = a_min / 2", true},
         {"bed_ratio_slope", "-", -20.0, 20.0, 0.0,
          "rho1: d ln(bed ratio) / d(d / a_min); < 0 when near-mesh spheres lose more in the bed", false}});
  }
  /// The single-particle law: what the probe measures.
  static double single_particle(const core::ScreenDesign& s, double d, std::span<const double> params) {
    return Law::probability(s, d, params.first(Law::kParameterCount));
  }
  /// In the bed: what the screen model uses.
  static double probability(const core::ScreenDesign& s, double d, std::span<const double> params) {
    const double p1 = single_particle(s, d, params);
    if (p1 <= 0.0) return 0.0;
    const double a_min = std::min(s.aperture_x, s.aperture_y);
    const double ratio =
        params[Law::kParameterCount] * std::exp(params[Law::kParameterCount + 1] * (d / a_min - 0.5));
    return std::min(1.0, ratio * p1);
  }
};

}  // namespace sift::process_models
