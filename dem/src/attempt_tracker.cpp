#include "sift/dem/attempt_tracker.hpp"

#include <cmath>

namespace sift::dem {

void AttemptTracker::open(State& s, double time, std::uint64_t id, std::int32_t size_class, const Vec3& x,
                          const Vec3& v, std::int64_t hole) {
  s.open = 1;
  s.hole = hole;
  ++s.attempts;
  AttemptEvent& e = s.current;
  e.time_s = time;
  e.particle = id;
  e.size_class = size_class;
  e.x = x.x;
  e.y = x.y;
  e.z = x.z;
  e.normal_speed = -v.z;
  e.tangential_speed = std::hypot(v.x, v.y);
  e.attempt_number = s.attempts;
  e.outcome = core::AttemptOutcome::kOpen;
}

void AttemptTracker::observe(double time, std::uint64_t id, std::int32_t size_class, const Vec3& x,
                             const Vec3& v, double radius, std::int64_t hole,
                             std::vector<AttemptEvent>& done) {
  const double lowest = x.z - radius;               // height of the lowest point above the top plane
  if (id >= state_.size() && lowest > 0.0) return;  // never near the deck yet: no state needed
  State& s = at(id);
  if (!s.open) {
    if (lowest <= 0.0) open(s, time, id, size_class, x, v, hole);
    return;
  }
  if (lowest > gap(radius)) {  // separated from the deck: a failed attempt
    s.current.outcome = core::AttemptOutcome::kFailure;
    done.push_back(s.current);
    s.open = 0;
    return;
  }
  if (hole >= 0 && s.hole >= 0 && hole != s.hole && lowest <= 0.0) {
    // Slid on into the next hole without passing the last: that was one failed attempt, this is another.
    s.current.outcome = core::AttemptOutcome::kFailure;
    done.push_back(s.current);
    open(s, time, id, size_class, x, v, hole);
    return;
  }
  if (s.hole < 0) s.hole = hole;  // started over a bar: the attempt belongs to the first hole reached
}

std::int32_t AttemptTracker::passed(double time, std::uint64_t id, std::vector<AttemptEvent>& done) {
  State& s = at(id);
  if (!s.open) {
    // Fell through between two observations without being seen at the top plane (only possible with a
    // huge step); count the pass as an attempt of its own.
    open(s, time, id, 0, {}, {}, -1);
  }
  s.current.outcome = core::AttemptOutcome::kPass;
  done.push_back(s.current);
  s.open = 0;
  return s.attempts;
}

std::int32_t AttemptTracker::left(std::uint64_t id, std::vector<AttemptEvent>& done) {
  if (id >= state_.size()) return 0;
  State& s = state_[id];
  if (s.open) {
    s.current.outcome = core::AttemptOutcome::kFailure;
    done.push_back(s.current);
    s.open = 0;
  }
  return s.attempts;
}

void AttemptTracker::flush_open(std::vector<AttemptEvent>& done) const {
  for (const State& s : state_)
    if (s.open) done.push_back(s.current);
}

}  // namespace sift::dem
