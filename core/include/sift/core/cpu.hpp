#pragma once
// How many threads a command should use when the user does not say: the cores this process may run on
// that other processes are not already using. The DEM step loop waits at a barrier every step, so a
// thread that shares its core with a busy process stalls all the others (docs/performance.md, "Busy
// machines"); one thread per idle core is then faster than one per core.
namespace sift::core {

/// Cores this process may run on (its CPU affinity mask; at least 1).
int usable_cores();

/// Of those, how many are idle now: the system's idle time over a short sample (sample_s, from
/// /proc/stat), rounded to the nearest core, at least 1 and at most usable_cores(). Without /proc/stat
/// it is usable_cores().
int idle_cores(double sample_s = 0.1);

/// The default thread count of sift's commands: idle_cores().
inline int default_threads() {
  return idle_cores();
}

}  // namespace sift::core
