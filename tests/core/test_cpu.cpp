// The default thread count follows the idle cores (docs/performance.md, "Busy machines").
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "sift/core/cpu.hpp"

namespace {

TEST(Cpu, IdleCoresAreBetweenOneAndTheUsableCores) {
  const int usable = sift::core::usable_cores();
  EXPECT_GE(usable, 1);
  const int idle = sift::core::idle_cores(0.05);
  EXPECT_GE(idle, 1);
  EXPECT_LE(idle, usable);
}

TEST(Cpu, EveryCoreBusyLeavesOneThread) {
  // With a spinning thread on every usable core the machine has no idle core (other processes only make
  // it busier): the count must fall to its floor of 1, not report the cores that exist.
  const int usable = sift::core::usable_cores();
  if (usable < 2) GTEST_SKIP() << "one core: nothing to tell apart";
  std::atomic<bool> stop{false};
  std::vector<std::thread> spinners;
  for (int k = 0; k < usable; ++k)
    spinners.emplace_back([&] {
      volatile double x = 1;
      while (!stop.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let the spinners reach their cores
  const int idle = sift::core::idle_cores(0.2);
  stop = true;
  for (auto& t : spinners) t.join();
  EXPECT_EQ(idle, 1);
}

}  // namespace
