#pragma once
// The attempt recorder (docs/physics.md, "Attempts and outflow"): an attempt is one approach of a particle to
// the deck. It begins when the particle's lowest point reaches the deck's top plane (deck frame) and ends
// when the particle passes (success) or rises more than a small gap above the top plane (failure). A particle
// that stays on the deck and slides makes one attempt per hole it crosses: entering the column of a new hole
// while still in contact closes the attempt as a failure and opens the next. Each attempt records which of
// the two began it (core::AttemptKind): a landing or a crossing.
//
// The same tracker serves the full screen simulation and the single-particle passage probe, so both
// count attempts the same way. State is per particle id (ids are dense, from 0).
#include <cstdint>
#include <span>
#include <vector>

#include "sift/core/events.hpp"
#include "sift/core/vec3.hpp"

namespace sift::dem {

using core::AttemptEvent;
using core::Vec3;

class AttemptTracker {
 public:
  /// gap_fraction: the separation gap as a fraction of the particle diameter.
  explicit AttemptTracker(double gap_fraction = 0.1) : gap_fraction_(gap_fraction) {}

  /// The separation gap for a sphere of `radius`: an attempt is open while the lowest point is within it
  /// of the top plane. The one definition the screen's bookkeeping and the probe use.
  double gap(double radius) const { return gap_fraction_ * 2.0 * radius; }

  /// Observes one particle after a step. x: centre in the deck frame (top face z = 0); v: velocity
  /// relative to the deck; hole: the hole whose column contains the centre (-1 over solid plate).
  /// Attempts that end are appended to `done`.
  void observe(double time, std::uint64_t id, std::int32_t size_class, const Vec3& x, const Vec3& v,
               double radius, std::int64_t hole, std::vector<AttemptEvent>& done);

  /// Whether observe() can change anything for particle `id` whose lowest point is `lowest` above the top
  /// plane: only when it touches the plane or is in an attempt. Most spheres of a bed are neither at any
  /// step; the screen's bookkeeping skips them (and their hole lookup) on this test.
  bool watches(std::uint64_t id, double lowest) const { return lowest <= 0.0 || in_attempt(id); }

  /// The particle passed through the deck: its open attempt (or a new one, if it fell through without
  /// ever being seen at the top plane) ends as a pass. Returns the number of attempts it made.
  std::int32_t passed(double time, std::uint64_t id, std::vector<AttemptEvent>& done);
  /// The particle left otherwise (oversize): an open attempt ends as a failure. Returns attempts made.
  std::int32_t left(std::uint64_t id, std::vector<AttemptEvent>& done);
  /// Attempts still open (end of run): appended with outcome kOpen.
  void flush_open(std::vector<AttemptEvent>& done) const;

  /// Makes room for the states of ids below `ids`: observe() then adds none, and calls for distinct ids
  /// may run concurrently.
  void reserve(std::uint64_t ids) {
    if (ids > state_.size()) {
      state_.resize(ids);
      open_.resize(ids);
      hole_.resize(ids, -1);
    }
  }

  std::int32_t attempts(std::uint64_t id) const { return id < state_.size() ? state_[id].attempts : 0; }
  bool in_attempt(std::uint64_t id) const { return id < open_.size() && open_[id] != 0; }

  /// Checkpoint support: the whole state as plain rows.
  struct State {
    AttemptEvent current;  // the open attempt (valid when open)
    std::int64_t hole = -1;
    std::int32_t attempts = 0;
    std::uint8_t open = 0;
  };
  std::span<const State> state() const { return state_; }
  void restore(std::span<const State> s);
  /// One particle's state, and its adoption by another tracker: a sphere that moves to another part of a
  /// decomposed screen takes its open attempt and its count with it.
  State state_of(std::uint64_t id) const { return id < state_.size() ? state_[id] : State{}; }
  void adopt(std::uint64_t id, const State& s) {
    State& mine = at(id);
    mine = s;
    open_[id] = s.open;
    hole_[id] = s.hole;
  }

 private:
  State& at(std::uint64_t id) {
    if (id >= state_.size()) reserve(id + 1);
    return state_[id];
  }
  void set_open(State& s, std::uint64_t id, bool open) {
    s.open = open ? 1 : 0;
    open_[id] = s.open;
  }
  void set_hole(State& s, std::uint64_t id, std::int64_t hole) {
    s.hole = hole;
    hole_[id] = hole;
  }
  void open(State& s, double time, std::uint64_t id, std::int32_t size_class, const Vec3& x, const Vec3& v,
            std::int64_t hole, core::AttemptKind kind);
  double gap_fraction_;
  std::vector<State> state_;
  // Dense copies of state_[id].open and .hole: the tests most observations end at, without touching
  // the ~100-byte states (ids are in no order of the slots, so each state is a cache miss).
  std::vector<std::uint8_t> open_;
  std::vector<std::int64_t> hole_;
};

}  // namespace sift::dem
