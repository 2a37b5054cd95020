#pragma once
// How many OS threads execute the engine's slot ranges, chosen from the measured step time
// (docs/performance.md, "Busy machines").
//
// The engine's results depend on its number of slot ranges P (--threads), never on how many OS threads
// run them: each range writes its own slots and scratch, and whatever crosses ranges is combined in range
// order. So the ranges can be run on fewer threads than P without changing a bit. That matters on a
// shared machine: threads meet at every pass of every step, and a thread whose core is taken by another
// process holds up the whole team for its time slices (on two cores with one busy, 2 threads ran the demo
// four times slower than 1). The pacer times the steps in windows of a few hundredths of a second, tries
// each candidate team (P, then halving down to 1: with P ranges on k threads a step takes ceil(P/k) range
// times, so only those counts are worth trying), keeps the fastest, and tries again later: soon after a
// change, rarely once the choice keeps winning, at once when the steps of a kept team of several threads
// slow down. It starts on one thread, so that a busy machine pays only the short tries.
// A pure policy: it reads no clock (the engine passes the step times), so it is tested with made-up ones.
#include <cstdint>
#include <vector>

namespace sift::dem {

class ThreadPacer {
 public:
  struct Options {
    double window_s = 0.05;  // a measurement of the kept team covers at least this much wall time...
    int window_steps = 8;    // ...and this many steps
    double try_s = 0.01;     // a try of another team: at least this much wall time, one step or more
    int hold_min = 8;        // windows kept on a choice before the others are tried again, just after a
    int hold_max = 64;       // change; doubling each time it wins again, up to this (about 3 s of steps)
    double alarm = 1.5;      // a window this much slower than the choice's own measure: try again now
  };

  /// `ranges`: the engine's slot ranges (P >= 1). `fixed_team` in [1, ranges]: always that many threads
  /// (benchmarks, tests); 0: adaptive.
  explicit ThreadPacer(int ranges, int fixed_team = 0) : ThreadPacer(ranges, fixed_team, Options{}) {}
  ThreadPacer(int ranges, int fixed_team, Options options);

  /// OS threads to run the next step's ranges on, in [1, ranges].
  int team() const { return candidates_[static_cast<std::size_t>(current_)]; }
  /// Whether the team can change (several candidates): else record() need not be called.
  bool adaptive() const { return candidates_.size() > 1; }
  /// The wall time of one step just run on team() threads.
  void record(double seconds);

  /// Steps recorded so far, and those of them on all P threads.
  std::int64_t steps() const { return steps_; }
  std::int64_t steps_on_all() const { return steps_on_all_; }

 private:
  void window_done(double mean_s);
  int other(int k) const { return k <= best_ ? k - 1 : k; }  // the k-th candidate other than best_, k >= 1

  Options options_;
  int ranges_ = 1;
  std::vector<int> candidates_;  // teams worth trying: P, ceil(P/2), ..., 1 (only P when fixed)
  std::vector<double> mean_;     // s per step of each candidate, from its last window
  int current_ = 0;              // candidate running now
  int best_ = 0;                 // candidate kept between tries
  int trying_ = 0;               // > 0: the tries of one round in progress, next candidate to try
  int hold_ = 0;                 // windows to keep best_ before the next round
  int held_ = 0;                 // windows kept so far
  bool alarmed_ = false;         // this round was started by a slowdown, not by the hold running out
  double reference_ = 0;         // s per step of best_ when it was chosen (0: not yet)
  double window_time_ = 0;
  int window_steps_ = 0;
  std::int64_t steps_ = 0, steps_on_all_ = 0;
};

}  // namespace sift::dem
