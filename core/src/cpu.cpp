#include "sift/core/cpu.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace sift::core {
namespace {

struct CpuTimes {
  bool ok = false;
  double idle = 0, total = 0;  // jiffies, all CPUs together
};

// The first line of /proc/stat: "cpu user nice system idle iowait irq softirq steal ...".
CpuTimes read_cpu_times() {
  std::ifstream in("/proc/stat");
  std::string line;
  if (!std::getline(in, line) || line.rfind("cpu ", 0) != 0) return {};
  std::istringstream fields(line.substr(4));
  CpuTimes t;
  double v = 0;
  for (int k = 0; fields >> v; ++k) {
    if (k == 8) break;  // guest times are already inside user and nice
    t.total += v;
    if (k == 3 || k == 4) t.idle += v;  // idle, iowait
  }
  t.ok = t.total > 0;
  return t;
}

}  // namespace

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

int idle_cores(double sample_s) {
  const int usable = usable_cores();
  const CpuTimes a = read_cpu_times();
  if (!a.ok) return usable;
  std::this_thread::sleep_for(std::chrono::duration<double>(sample_s));
  const CpuTimes b = read_cpu_times();
  if (!b.ok || b.total <= a.total) return usable;
  // /proc/stat counts every CPU of the machine; what this process may use is its share of the idle.
  const int online = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const double idle = online * (b.idle - a.idle) / (b.total - a.total);
  return std::clamp(static_cast<int>(std::lround(idle)), 1, usable);
}

}  // namespace sift::core
