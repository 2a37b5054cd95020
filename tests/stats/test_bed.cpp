// The bed per deck segment (stats/bed.hpp; docs/physics.md, "Bed quantities") on hand-made frames and
// events whose answers follow by hand: holdup = mass / segment area, depth = 2 x the mass-weighted mean
// height of centres above the deck's top face at the frame's time, flow = fed - passed upstream (half of
// the segment's own), speed = flow / holdup per metre, attempts per metre = attempts / (mean count through
// the segment's ends x its length).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sift/core/errors.hpp"
#include "sift/stats/bed.hpp"

namespace {

using namespace sift::core;

ScreenDesign design() {
  ScreenDesign d;
  d.length = 0.6;
  d.width = 0.065;
  d.thickness = 1e-3;
  d.amplitude = 1e-3;
  d.frequency_hz = 20;
  d.vibration_angle_rad = std::numbers::pi / 2;
  return d;
}

TEST(Bed, HoldupDepthFlowSpeedAndAttemptsPerSegment) {
  const Material mat;  // 2500 kg/m3
  BedAccumulator bed(design(), mat, 2, 2);
  // A quarter period in: the deck's top face is raised by the whole amplitude, 1 mm.
  SnapshotFrame f;
  f.time_s = 0.0125;
  auto put = [&f](double y, double h, double d, int cls) {
    f.position.push_back({0.01, y, 1e-3 + h});
    f.velocity.push_back({0, 0.1, 0});
    f.diameter.push_back(d);
    f.size_class.push_back(cls);
    f.id.push_back(f.id.size());
  };
  put(0.10, 1e-3, 2e-3, 0);     // segment 0, 1 mm above the plate
  put(0.20, 3e-3, 2e-3, 0);     // segment 0, 3 mm above
  put(0.15, -1.5e-3, 2e-3, 0);  // below the plate's bottom face: through a hole, not on the deck
  put(0.61, 1e-3, 2e-3, 0);     // past the discharge end
  put(0.40, 2e-3, 4e-3, 1);     // segment 1
  bed.add(f);
  EXPECT_EQ(bed.frames(), 1);

  std::vector<FeedEvent> feed;
  for (int i = 0; i < 10; ++i) feed.push_back({1.0, static_cast<std::uint64_t>(i), 0, 0.1, 1e-3});
  feed.push_back({11.0, 99, 0, 0.1, 1e-3});  // after the window: left out
  std::vector<OutflowEvent> out;
  for (int i = 0; i < 4; ++i)
    out.push_back({2.0, static_cast<std::uint64_t>(i), 0, 0.4, 1e-3, 1.0, 3, OutflowKind::kUndersize});
  out.push_back({2.0, 8, 0, 0.6, 1e-3, 1.0, 3, OutflowKind::kOversize});  // over the end: no flow change
  std::vector<AttemptEvent> att;
  for (int i = 0; i < 15; ++i)
    att.push_back({1.5, static_cast<std::uint64_t>(i % 10), 0, 0, 0.2, 0, 0.1, 0.1, 1});
  for (int i = 0; i < 12; ++i)
    att.push_back({1.5, static_cast<std::uint64_t>(i % 10), 0, 0, 0.45, 0, 0.1, 0.1, 2});
  // Outcomes for p along the deck: in segment 0, 3 passes of 15; in segment 1, 4 passes, 2 still open
  // (no outcome: they count for the rate, not for p) and 6 failures.
  for (int i = 0; i < 3; ++i) att[i].outcome = AttemptOutcome::kPass;
  for (int i = 15; i < 19; ++i) att[i].outcome = AttemptOutcome::kPass;
  for (int i = 19; i < 21; ++i) att[i].outcome = AttemptOutcome::kOpen;

  const BedProfile b = bed.finish(att, out, feed, 0.0, 10.0);
  const double m2 = mat.sphere_mass(2e-3), m4 = mat.sphere_mass(4e-3), area = 0.3 * 0.065;
  ASSERT_EQ(b.holdup_kg_m2.size(), 2u);
  // Exact up to rounding: the sums are of a few terms.
  EXPECT_NEAR(b.holdup_kg_m2[0], 2 * m2 / area, 1e-12);
  EXPECT_NEAR(b.holdup_kg_m2[1], m4 / area, 1e-12);
  EXPECT_NEAR(b.depth_m[0], 4e-3, 1e-12);  // 2 x mean(1, 3) mm
  EXPECT_NEAR(b.depth_m[1], 4e-3, 1e-12);  // 2 x 2 mm
  EXPECT_NEAR(b.mean_diameter_m[1], 4e-3, 1e-15);
  EXPECT_NEAR(b.mass_flow_kg_s[0], 0.5 * 10e-3 / 10, 1e-15);
  EXPECT_NEAR(b.mass_flow_kg_s[1], (10e-3 - 0.5 * 4e-3) / 10, 1e-15);
  EXPECT_NEAR(b.transport_speed_m_s[0], b.mass_flow_kg_s[0] / (2 * m2 / 0.3), 1e-12);
  EXPECT_NEAR(b.attempts_per_m[0][0], 15 / (0.5 * 10 * 0.3), 1e-12);
  EXPECT_NEAR(b.attempts_per_m[0][1], 12 / (0.5 * (10 + 6) * 0.3), 1e-12);
  EXPECT_TRUE(std::isnan(b.attempts_per_m[1][0])) << "nothing of class 1 travelled: undefined, not 0";
  EXPECT_DOUBLE_EQ(b.p_per_attempt[0][0], 3.0 / 15.0);
  EXPECT_DOUBLE_EQ(b.p_per_attempt[0][1], 4.0 / 10.0);
  EXPECT_TRUE(std::isnan(b.p_per_attempt[1][0])) << "no attempt of class 1: undefined, not 0";
  EXPECT_EQ(b.closed_attempts[0][1], 10.0);
  EXPECT_NEAR(b.mean_depth_m, 4e-3, 1e-12);
  EXPECT_NEAR(b.transport_speed_m_s_mean, (b.mass_flow_kg_s[0] + b.mass_flow_kg_s[1]) / ((2 * m2 + m4) / 0.3),
              1e-12);
  EXPECT_NEAR(b.bulk_density_kg_m3, (b.holdup_kg_m2[0] + b.holdup_kg_m2[1]) / 8e-3, 1e-9);
}

TEST(Bed, WithoutFramesOnlyTheEventQuantities) {
  BedAccumulator bed(design(), Material{}, 3, 1);
  const std::vector<FeedEvent> feed = {{1.0, 1, 0, 0.05, 1e-3}};
  const BedProfile b = bed.finish({}, {}, feed, 0.0, 2.0);
  EXPECT_EQ(b.frames, 0);
  EXPECT_TRUE(b.holdup_kg_m2.empty());
  EXPECT_TRUE(std::isnan(b.mean_depth_m));
  ASSERT_EQ(b.mass_flow_kg_s.size(), 3u);
  EXPECT_NEAR(b.mass_flow_kg_s[2], 1e-3 / 2.0, 1e-15);
}

TEST(Bed, BadInputNamesTheField) {
  EXPECT_THROW(BedAccumulator(design(), Material{}, 0, 1), InputError);
  Material m;
  m.density_kg_m3 = 0;
  EXPECT_THROW(BedAccumulator(design(), m, 4, 1), InputError);
  BedAccumulator bed(design(), Material{}, 2, 1);
  const std::vector<FeedEvent> feed = {{1.0, 1, 5, 0.05, 1e-3}};  // class 5 of a 1-class feed
  EXPECT_THROW((void)bed.finish({}, {}, feed, 0.0, 2.0), InputError);
}

}  // namespace
