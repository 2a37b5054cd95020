#pragma once
// A folder that study, goal and space files can point into: two valid cases (base.toml and demo.toml,
// small copies of data/cases) and a fit file, created once per fuzzing process under $TMPDIR (or /tmp).
// The seed corpora refer to them by these relative names. Harnesses also keep their scratch files there.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace sift::fuzz {

inline const char* kBaseCase = R"([deck]
name = "square"
aperture_x_mm = 3.5
aperture_y_mm = 3.5
bar_x_mm = 3
bar_y_mm = 3
length_mm = 200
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
rate_kg_s = 0.02
diameters_mm = [1.5, 2, 2.5, 3, 4]
mass_fractions = [0.2, 0.2, 0.2, 0.2, 0.2]
zone_start_mm = 0
zone_length_mm = 30
[run]
end_time_s = 2.0
steady_from_s = 1.0
segments = 10
seed = 1
)";

// Goal files only check that their fit file exists (sift optimize reads it; fuzz_fit_json fuzzes that).
inline const char* kFit =
    R"({"model": "geometric-constant", "parameters": {"attempts_per_m": {"value": 150}}})";

/// The folder (created on first use, removed at exit), with base.toml, cases/demo.toml and fit.json in it.
inline const std::string& files_dir() {
  // A pointer, never destroyed: the exit handler that removes the folder runs after static destructors.
  static const std::string* dir = [] {
    namespace fs = std::filesystem;
    const char* tmp = std::getenv("TMPDIR");
    const fs::path d =
        fs::path(tmp && *tmp ? tmp : "/tmp") / ("sift_fuzz_files_" + std::to_string(::getpid()));
    fs::create_directories(d / "cases");
    for (const char* name : {"base.toml", "cases/demo.toml"}) std::ofstream(d / name) << kBaseCase;
    std::ofstream(d / "fit.json") << kFit;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(*dir, ec);
    });
    return new std::string(d.string());
  }();
  return *dir;
}

}  // namespace sift::fuzz
