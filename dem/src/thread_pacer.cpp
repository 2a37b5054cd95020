#include "sift/dem/thread_pacer.hpp"

#include <algorithm>

namespace sift::dem {

ThreadPacer::ThreadPacer(int ranges, int fixed_team, Options options)
    : options_(options), ranges_(std::max(1, ranges)) {
  if (fixed_team > 0) {
    candidates_ = {std::min(fixed_team, ranges_)};
  } else {
    for (int k = ranges_;; k = (k + 1) / 2) {
      candidates_.push_back(k);
      if (k == 1) break;
    }
  }
  mean_.assign(candidates_.size(), 0.0);
  // Start on the smallest team (cheap wherever the machine stands) and try the others after one window.
  best_ = current_ = static_cast<int>(candidates_.size()) - 1;
}

void ThreadPacer::record(double seconds) {
  ++steps_;
  if (team() == ranges_) ++steps_on_all_;
  if (candidates_.size() == 1) return;
  window_time_ += seconds;
  ++window_steps_;
  // A try is short: on a busy machine one step of the full team can take a time slice of the other
  // process (tens of ms), and a try is what such a machine pays for each round.
  const bool done = trying_ > 0 ? window_time_ >= options_.try_s
                                : window_time_ >= options_.window_s && window_steps_ >= options_.window_steps;
  if (!done) return;
  const double mean = window_time_ / window_steps_;
  window_time_ = 0;
  window_steps_ = 0;
  window_done(mean);
}

void ThreadPacer::window_done(double mean_s) {
  mean_[static_cast<std::size_t>(current_)] = mean_s;
  const int n = static_cast<int>(candidates_.size());
  if (trying_ == 0) {  // keeping best_: its measure is fresh now
    ++held_;
    // A slowdown is worth a round only for a team larger than the smallest: fewer threads may then
    // be faster; the smallest team's slowdown is more load on the machine or a larger bed.
    const bool slowed = best_ + 1 < n && reference_ > 0 && mean_s > options_.alarm * reference_;
    if (held_ < hold_ && !slowed) return;
    alarmed_ = slowed;
    trying_ = 1;
    current_ = other(1);
    return;
  }
  if (trying_ < n - 1) {  // the round goes on with the next candidate
    current_ = other(++trying_);
    return;
  }
  // The round is complete: every candidate measured within the last few windows.
  int fastest = 0;
  for (int k = 1; k < n; ++k)
    if (mean_[static_cast<std::size_t>(k)] < mean_[static_cast<std::size_t>(fastest)]) fastest = k;
  // A choice that wins again is tried less often; a new one, or one confirmed after a slowdown (the
  // machine changed), is tried again soon.
  hold_ = fastest == best_ && !alarmed_ ? std::clamp(2 * hold_, options_.hold_min, options_.hold_max)
                                        : options_.hold_min;
  best_ = current_ = fastest;
  reference_ = mean_[static_cast<std::size_t>(fastest)];
  trying_ = held_ = 0;
  alarmed_ = false;
}

}  // namespace sift::dem
