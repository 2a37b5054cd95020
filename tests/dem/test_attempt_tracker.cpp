// The attempt recorder's bookkeeping on hand-made trajectories (docs/physics.md, "Attempts and outflow"):
// which of a particle's approaches are attempts, how each ends, and whether it began as a landing or as a
// crossing into a new hole while on the deck.
#include <gtest/gtest.h>

#include <vector>

#include "sift/dem/attempt_tracker.hpp"

namespace {

using sift::core::AttemptEvent;
using sift::core::AttemptKind;
using sift::core::AttemptOutcome;
using sift::dem::AttemptTracker;
using sift::dem::Vec3;

constexpr double kRadius = 1e-3;  // a 2 mm sphere: the separation gap is 0.2 mm

// The centre at height `lowest` + radius above the plate, moving along the deck.
Vec3 at(double lowest) {
  return {0.0, 0.0, lowest + kRadius};
}

TEST(AttemptTracker, LandingsAndCrossingsAreToldApart) {
  AttemptTracker t;
  std::vector<AttemptEvent> done;
  const Vec3 v{0.0, 0.2, -0.1};
  t.observe(0.00, 0, 2, at(1e-3), v, kRadius, -1, done);  // in flight: nothing
  t.observe(0.01, 0, 2, at(0.0), v, kRadius, 3, done);    // lands over hole 3: a landing opens
  t.observe(0.02, 0, 2, at(-1e-4), v, kRadius, 3, done);  // still in hole 3
  t.observe(0.03, 0, 2, at(0.0), v, kRadius, 4, done);    // slides on into hole 4: a crossing opens
  t.observe(0.04, 0, 2, at(1e-4), v, kRadius, -1, done);  // within the gap over the bar: still open
  t.observe(0.05, 0, 2, at(5e-4), v, kRadius, -1, done);  // thrown clear: the crossing failed
  t.observe(0.06, 0, 2, at(-1e-5), v, kRadius, 7, done);  // lands again: a landing
  EXPECT_EQ(t.passed(0.07, 0, done), 3);                  // and passes through hole 7
  ASSERT_EQ(done.size(), 3u);
  EXPECT_EQ(done[0].kind, AttemptKind::kLanding);
  EXPECT_EQ(done[0].outcome, AttemptOutcome::kFailure);
  EXPECT_DOUBLE_EQ(done[0].time_s, 0.01);
  EXPECT_EQ(done[1].kind, AttemptKind::kCrossing);
  EXPECT_EQ(done[1].outcome, AttemptOutcome::kFailure);
  EXPECT_DOUBLE_EQ(done[1].time_s, 0.03);
  EXPECT_EQ(done[2].kind, AttemptKind::kLanding);
  EXPECT_EQ(done[2].outcome, AttemptOutcome::kPass);
  EXPECT_EQ(done[2].attempt_number, 3);
}

TEST(AttemptTracker, AParticleSeenOnlyWhenItPassedMadeOneLanding) {
  AttemptTracker t;
  std::vector<AttemptEvent> done;
  EXPECT_EQ(t.passed(0.5, 9, done), 1);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].kind, AttemptKind::kLanding);
  EXPECT_EQ(done[0].outcome, AttemptOutcome::kPass);
}

TEST(AttemptTracker, AnOpenAttemptKeepsItsKindThroughACheckpoint) {
  AttemptTracker t;
  std::vector<AttemptEvent> done;
  const Vec3 v{0.0, 0.2, 0.0};
  t.observe(0.0, 1, 0, at(0.0), v, kRadius, 1, done);
  t.observe(0.1, 1, 0, at(0.0), v, kRadius, 2, done);  // a crossing, left open
  AttemptTracker resumed;
  resumed.restore(t.state());
  std::vector<AttemptEvent> open;
  resumed.flush_open(open);
  ASSERT_EQ(open.size(), 1u);
  EXPECT_EQ(open[0].kind, AttemptKind::kCrossing);
  EXPECT_EQ(open[0].outcome, AttemptOutcome::kOpen);
}

}  // namespace
