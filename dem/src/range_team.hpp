#pragma once
// Runs an engine pass's slot ranges on a team of OS threads (private to dem). The ranges are the unit of
// the results (each writes its own slots and scratch, docs/performance.md "Busy machines"), so which
// thread runs which range, and on how many threads, changes nothing; the team size is ThreadPacer's.
#ifdef _OPENMP
#include <omp.h>
#endif

namespace sift::dem {

/// Calls f(t) once for every range t in [0, ranges), on `team` threads (1: on this one, without opening
/// a parallel region, which costs microseconds: the whole step of a small engine).
template <class F>
void run_ranges(int ranges, int team, F&& f) {
  if (team <= 1 || ranges <= 1) {
    for (int t = 0; t < ranges; ++t) f(t);
    return;
  }
  // Static, round robin: thread t always runs the same ranges, whose spheres then stay in its core's
  // cache from step to step (a dynamic schedule let ranges hop between cores: 6 % slower on the base case
  // at 2 threads). A thread that stalls is the pacer's to handle, by a smaller team.
#pragma omp parallel for num_threads(team) schedule(static, 1)
  for (int t = 0; t < ranges; ++t) f(t);
}

}  // namespace sift::dem
