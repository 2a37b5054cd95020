#pragma once
// The parts of a test case file that most tests share: the vibration, the particle material and the deck
// contact of the reference material (E = 1e7 Pa, sigma = 0.29, mu_s = 0.3, mu_r = 0.002). Tests write
// their own [deck], [feed] and [run] around it.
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

/// A stroke normal to the deck (1 mm at 20 Hz) and the reference material.
inline const std::string kReferencePhysicsToml = R"([vibration]
amplitude_mm = 1.0
frequency_hz = 20
angle_deg = 90
)" + kReferenceMaterialToml;

}  // namespace sift::test
