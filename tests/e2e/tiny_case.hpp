#pragma once
// The tiny screen the end-to-end tests run: a 52 mm x 13 mm strip of the base deck (3.5 mm square
// apertures, 3 mm bars) fed 4 g/s of three classes for 0.4 s, small enough for a run of a few seconds.
namespace sift::testing {

inline constexpr const char* kTinyCase = R"([deck]
name = "tiny"
aperture_x_mm = 3.5
aperture_y_mm = 3.5
bar_x_mm = 3.0
bar_y_mm = 3.0
length_mm = 52
width_mm = 13
thickness_mm = 1.0
incline_deg = 15
[vibration]
amplitude_mm = 1.0
frequency_hz = 20
angle_deg = 45
[material]
density_kg_m3 = 2500
young_pa = 1e7
poisson = 0.29
sliding_friction = 0.3
rolling_friction = 0.002
damping_s = 5.85e-5
[deck_contact]
sliding_friction = 0.3
rolling_friction = 0.002
damping_s = 5.85e-5
[feed]
rate_kg_s = 0.004
diameters_mm = [2.0, 3.0, 4.0]
mass_fractions = [0.4, 0.3, 0.3]
zone_length_mm = 15
drop_height_mm = 8
[run]
end_time_s = 0.4
steady_from_s = 0.1
snapshot_every_s = 0.05
checkpoint_every_s = 0.05
seed = 7
)";

}  // namespace sift::testing
