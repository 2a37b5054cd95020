// The feed of a screen run: spheres are released into the feed zone of the deck as it is now, displaced
// by its vibration, so none starts inside the back wall. A sphere placed in the wall starts with an
// overlap of a good part of its radius and is shot off at metres per second.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "../common/case_toml.hpp"
#include "sift/dem/screen_simulation.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"

namespace {

// A stroke at 45 deg moves the deck (and its back wall) by up to 0.71 mm along the deck; a dense feed of
// 1 mm spheres over the first 20 mm, next to the wall.
const std::string kCase = R"([deck]
name = "feed"
aperture_x_mm = 3.5
aperture_y_mm = 3.5
bar_x_mm = 3.0
bar_y_mm = 3.0
length_mm = 65
width_mm = 13
thickness_mm = 1.0
incline_deg = 15
[vibration]
amplitude_mm = 1.0
frequency_hz = 20
angle_deg = 45
)" + sift::test::kReferenceMaterialToml +
                          R"([feed]
rate_kg_s = 0.02
diameters_mm = [1.0]
mass_fractions = [1.0]
zone_length_mm = 20
drop_height_mm = 10
[run]
end_time_s = 0.03
steady_from_s = 0.01
snapshot_every_s = 0.01
checkpoint_every_s = 0.01
seed = 3
)";

TEST(ScreenFeed, NoSphereIsReleasedInsideTheMovingBackWall) {
  const auto c = sift::core::parse_case(kCase);
  const auto path =
      std::filesystem::temp_directory_path() / ("sift-feed-" + std::to_string(getpid()) + ".h5");
  sift::dem::ScreenSimulation sim(c, 1, 3);
  {
    sift::core::RunFileWriter out(path.string(), c, 3, c.run.time_step_s);
    sim.run_to(c.run.end_time_s, &out, {});
  }
  std::filesystem::remove(path);
  // Six batches released at deck phases 0 .. 0.5 cycle. A sphere falls at most 10 mm + its release band
  // (v < 0.6 m/s), the deck moves at A w = 0.13 m/s, and the inlet speed is 0.1 m/s: nothing may be
  // faster than 1 m/s, while a sphere started in the wall leaves it at about 2 m/s.
  const auto& p = sim.engine().particles();
  double top = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (sim.engine().alive(i)) top = std::max(top, std::sqrt(sift::core::norm2(p.v[i])));
  EXPECT_GT(p.size(), 100u);
  EXPECT_LT(top, 1.0);
}

}  // namespace
