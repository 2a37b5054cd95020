// The pacer's choice of how many OS threads run the engine's slot ranges (thread_pacer.hpp,
// docs/performance.md "Busy machines"), fed with made-up step times: a machine where the full team is
// slower (a busy core), one where it is faster, and one that becomes busy in the middle of a run.
#include <gtest/gtest.h>

#include <functional>

#include "sift/dem/thread_pacer.hpp"

namespace sift::dem {
namespace {

// Runs `steps` steps whose wall time is cost(team, step) and returns the steps spent on each team size.
std::vector<std::int64_t> run(ThreadPacer& pacer, int steps, const std::function<double(int, int)>& cost,
                              int from = 0) {
  std::vector<std::int64_t> on(9, 0);
  for (int k = from; k < from + steps; ++k) {
    const int team = pacer.team();
    ++on[static_cast<std::size_t>(team)];
    pacer.record(cost(team, k));
  }
  return on;
}

TEST(ThreadPacer, KeepsOneThreadWhenTheFullTeamIsSlower) {
  // One core busy: 2 threads take 3 ms a step (waiting for the descheduled one), 1 thread 1 ms. Over 20 s
  // of steps, the probes of the full team (one window of 0.05 s each, ever rarer) cost a few per cent.
  ThreadPacer pacer(2);
  const auto on = run(pacer, 20000, [](int team, int) { return team == 2 ? 3e-3 : 1e-3; });
  EXPECT_EQ(pacer.team(), 1);
  // Wall time: all steps at 1 ms would be 20 s. Bound: the first window on 2 threads (0.05 s), then
  // tries after 4, 8, 16, 32, 64, 64... windows of 0.05 s: well under 5 % of the run.
  const double wall = on[2] * 3e-3 + on[1] * 1e-3;
  EXPECT_LT(wall, 1.05 * 20.0) << on[2] << " steps on 2 threads";
  EXPECT_EQ(pacer.steps(), 20000);
  EXPECT_EQ(pacer.steps_on_all(), on[2]);
}

TEST(ThreadPacer, KeepsTheFullTeamWhenItIsFaster) {
  ThreadPacer pacer(2);
  const auto on = run(pacer, 40000, [](int team, int) { return team == 2 ? 0.6e-3 : 1e-3; });
  EXPECT_EQ(pacer.team(), 2);
  const double wall = on[2] * 0.6e-3 + on[1] * 1e-3;
  EXPECT_LT(wall, 1.03 * 40000 * 0.6e-3) << on[1] << " steps on 1 thread";
}

TEST(ThreadPacer, MovesToOneThreadSoonAfterTheMachineBecomesBusy) {
  ThreadPacer pacer(2);
  auto cost = [](int team, int step) {
    const bool busy = step >= 20000;  // from 12 s of the run on, one core is taken
    return team == 2 ? (busy ? 3e-3 : 0.6e-3) : 1e-3;
  };
  run(pacer, 20000, cost);
  ASSERT_EQ(pacer.team(), 2);
  // The slowdown is seen within a window of the kept team (0.05 s, under 20 steps at 3 ms), the round
  // that follows tries one thread for a window (50 steps), and keeps it.
  const auto on = run(pacer, 200, cost, 20000);
  EXPECT_LT(on[2], 40);
  EXPECT_EQ(pacer.team(), 1);
  // And back to two threads once the core is free again (tried again within hold_min windows after the
  // change, then rarer).
  run(
      pacer, 20000, [](int team, int) { return team == 2 ? 0.6e-3 : 1e-3; }, 20200);
  EXPECT_EQ(pacer.team(), 2);
}

TEST(ThreadPacer, TriesHalvingTeamsOfALargerCount) {
  // Eight ranges: a step on k threads takes ceil(8 / k) range times plus a waiting cost that grows with
  // k (busy cores); 2 threads is the best of 8, 4, 2, 1, and 3 (not a candidate) is never asked for.
  ThreadPacer pacer(8);
  const auto on = run(pacer, 20000, [](int team, int) {
    const int per_thread = (8 + team - 1) / team;
    return 1e-4 * per_thread + (team > 2 ? 2e-3 : 0.0);
  });
  EXPECT_EQ(pacer.team(), 2);
  EXPECT_EQ(on[3] + on[5] + on[6] + on[7], 0);
}

TEST(ThreadPacer, AFixedTeamNeverChanges) {
  ThreadPacer pacer(4, 3);
  const auto on = run(pacer, 5000, [](int team, int) { return team * 1e-3; });
  EXPECT_EQ(on[3], 5000);
  EXPECT_EQ(pacer.steps_on_all(), 0);  // 3 of 4
  ThreadPacer one(1);
  EXPECT_EQ(run(one, 100, [](int, int) { return 1.0; })[1], 100);
}

}  // namespace
}  // namespace sift::dem
