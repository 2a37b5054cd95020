#pragma once
// A simulation case: the screen design, what is fed, the material, and how the run is controlled. The case
// file (TOML) that holds one is read by the input/output library (sift/io/case.hpp).
#include <cstdint>
#include <string>

#include "sift/core/feed.hpp"
#include "sift/core/material.hpp"
#include "sift/core/screen_design.hpp"

namespace sift::core {

/// The stop rule (run.stop_when_ci_pp; docs/physics.md, "Stopping when the answer is known"): a run ends
/// at the first checkpoint inside its steady window where every passable class's 95 % interval of
/// % passing is narrower than the target and the outflow is steady, instead of at end_time_s (which
/// stays the upper bound).
struct StopRule {
  /// Target half-width of the 95 % interval of % passing, percentage points: (0, 50] as the case schema
  /// bounds it; 0 is off (the key absent).
  double ci_half_width_pp = 0;

  bool on() const { return ci_half_width_pp > 0; }
  bool operator==(const StopRule&) const = default;
};

struct RunControl {
  double end_time_s = 1.0;
  double time_step_s = 0.0;    // 0: automatic (TimeStepLimits::recommended)
  double steady_from_s = 0.0;  // passings are counted from here to the end
  double snapshot_every_s = 0.05;
  double checkpoint_every_s = 0.5;
  double max_impact_speed_m_s = 1.0;  // the speed the automatic time step must resolve
  double skin = 0.5e-3;               // Verlet skin, m
  int segments = 10;                  // along-deck segments for the passing distribution
  std::uint64_t seed = 1;
  StopRule stop;  // off unless the case sets run.stop_when_ci_pp

  bool operator==(const RunControl&) const = default;
};

struct Case {
  ScreenDesign design;
  Feed feed;
  Material material;               // particles (and the elastic constants of particle-deck contacts)
  SurfaceProperties deck_surface;  // friction and damping of particle-deck contacts
  RunControl run;
  std::string source_text;  // the TOML as read, echoed into run files

  bool operator==(const Case&) const = default;
};

}  // namespace sift::core
