#pragma once
// The parts of a test case file that most tests share: the vibration, the particle material and the deck
// contact of the reference material (E = 1e7 Pa, sigma = 0.29, mu_s = 0.3, mu_r = 0.002), and the base
// case's deck. Tests write their own [feed] and [run] (and [deck], where it matters) around them.
#include <string>

namespace sift::test {

/// [material] and [deck_contact] of the reference material.
inline const std::string kReferenceMaterialToml = R"([material]
density_kg_m3 = 2500
young_pa = 1e7
poisson = 0.29
sliding_friction = 0.3
rolling_friction = 0.002
damping_s = 1e-5
[deck_contact]
sliding_friction = 0.3
rolling_friction = 0.002
damping_s = 1e-5
)";

/// The base case's [deck] (data/cases/base.toml): 3.5 mm square holes, 3 mm bars, 600 x 65 mm, 15 deg.
inline const std::string kBaseDeckToml = R"([deck]
aperture_x_mm = 3.5
aperture_y_mm = 3.5
bar_x_mm = 3.0
bar_y_mm = 3.0
length_mm = 600
width_mm = 65
thickness_mm = 1.0
incline_deg = 15
)";

/// A stroke normal to the deck (1 mm at 20 Hz).
inline const std::string kReferenceVibrationToml = R"([vibration]
amplitude_mm = 1.0
frequency_hz = 20
angle_deg = 90
)";

/// The stroke and the reference material.
inline const std::string kReferencePhysicsToml = kReferenceVibrationToml + kReferenceMaterialToml;

}  // namespace sift::test
