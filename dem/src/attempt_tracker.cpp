#include "sift/dem/attempt_tracker.hpp"

#include <cmath>

namespace sift::dem {

void AttemptTracker::open(State& s, double time, std::uint64_t id, std::int32_t size_class, const Vec3& x,
                          const Vec3& v, std::int64_t hole, core::AttemptKind kind) {
  set_open(s, id, true);
  set_hole(s, id, hole);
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
  e.kind = kind;
}

void AttemptTracker::observe(double time, std::uint64_t id, std::int32_t size_class, const Vec3& x,
                             const Vec3& v, double radius, std::int64_t hole,
                             std::vector<AttemptEvent>& done) {
  const double lowest = x.z - radius;  // height of the lowest point above the top plane
  // Out of an attempt and above the top plane: nothing changes. Decided on the dense flags, so that the
  // spheres in flight or high in the bed (most of them, every step) never touch their ~100-byte states.
  if (!watches(id, lowest)) return;
  // In an attempt and staying in it (still within the gap, not slid into another hole): at most the
  // attempt's hole is learnt. Decided on the dense copies too, as it is for the whole bottom layer.
  if (in_attempt(id) && lowest <= gap(radius)) {
    const std::int64_t h = hole_[id];
    if (!(hole >= 0 && h >= 0 && hole != h && lowest <= 0.0)) {
      if (h < 0 && hole >= 0) set_hole(state_[id], id, hole);  // started over a bar: the first hole reached
      return;
    }
  }
  State& s = at(id);
  if (!s.open) {
    if (lowest <= 0.0) open(s, time, id, size_class, x, v, hole, core::AttemptKind::kLanding);
    return;
  }
  if (lowest > gap(radius)) {  // separated from the deck: a failed attempt
    s.current.outcome = core::AttemptOutcome::kFailure;
    done.push_back(s.current);
    set_open(s, id, false);
    return;
  }
  if (hole >= 0 && s.hole >= 0 && hole != s.hole && lowest <= 0.0) {
    // Slid on into the next hole without passing the last: that was one failed attempt, this is another.
    s.current.outcome = core::AttemptOutcome::kFailure;
    done.push_back(s.current);
    open(s, time, id, size_class, x, v, hole, core::AttemptKind::kCrossing);
    return;
  }
}

std::int32_t AttemptTracker::passed(double time, std::uint64_t id, std::vector<AttemptEvent>& done) {
  State& s = at(id);
  if (!s.open) {
    // Fell through between two observations without being seen at the top plane (only possible with a
    // huge step); count the pass as an attempt of its own.
    open(s, time, id, 0, {}, {}, -1, core::AttemptKind::kLanding);
  }
  s.current.outcome = core::AttemptOutcome::kPass;
  done.push_back(s.current);
  set_open(s, id, false);
  return s.attempts;
}

std::int32_t AttemptTracker::left(std::uint64_t id, std::vector<AttemptEvent>& done) {
  if (id >= state_.size()) return 0;
  State& s = state_[id];
  if (s.open) {
    s.current.outcome = core::AttemptOutcome::kFailure;
    done.push_back(s.current);
    set_open(s, id, false);
  }
  return s.attempts;
}

void AttemptTracker::restore(std::span<const State> s) {
  state_.assign(s.begin(), s.end());
  open_.resize(state_.size());
  hole_.resize(state_.size());
  for (std::size_t k = 0; k < state_.size(); ++k) {
    open_[k] = state_[k].open;
    hole_[k] = state_[k].hole;
  }
}

void AttemptTracker::flush_open(std::vector<AttemptEvent>& done) const {
  for (const State& s : state_)
    if (s.open) done.push_back(s.current);
}

}  // namespace sift::dem
