#pragma once
// Particle state as a structure of arrays: each quantity is one contiguous array indexed by particle slot,
// so the step loop streams exactly the fields it uses. Slots are reordered (by cell, for locality) and
// compacted (removals) only between steps, by the engine; `id` is the particle's name for the whole run.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <span>
#include <type_traits>
#include <vector>

#include "sift/core/vec3.hpp"
#include "sift/dem/load.hpp"
#include "sift/dem/mindlin_tangential.hpp"

namespace sift::dem {

using core::Vec3;

/// Tangential histories of a sphere's contacts with deck features, keyed by feature (DeckTouch::feature).
struct DeckHistory {
  static constexpr int kSlots = 4;
  std::int64_t feature[kSlots] = {0, 0, 0, 0};  // 0: free slot
  TangentialHistory h[kSlots];

  /// Assigns a slot to each of this step's features (-1: none left) and frees the slots of features no
  /// longer touched. A feature touched for the first time inherits the history of a feature that was
  /// touched last step and no longer is: a sphere sliding from the top face over a rim edge onto a hole
  /// wall keeps its tangential spring, so friction does not drop to zero at the edge.
  void assign(const std::int64_t* keys, int n, int* slot_of) {
    bool used[kSlots] = {};
    for (int q = 0; q < n; ++q) {
      slot_of[q] = -1;
      for (int s = 0; s < kSlots; ++s)
        if (feature[s] == keys[q]) {
          slot_of[q] = s;
          used[s] = true;
        }
    }
    for (int q = 0; q < n; ++q) {
      if (slot_of[q] >= 0) continue;
      int vanished = -1, free_slot = -1;
      for (int s = 0; s < kSlots; ++s) {
        if (used[s]) continue;
        if (feature[s] != 0 && vanished < 0) vanished = s;
        if (feature[s] == 0 && free_slot < 0) free_slot = s;
      }
      const int s = vanished >= 0 ? vanished : free_slot;
      if (s < 0) continue;  // more simultaneous features than slots: this one gets no memory
      if (vanished < 0) h[s] = {};
      feature[s] = keys[q];
      used[s] = true;
      slot_of[q] = s;
    }
    for (int s = 0; s < kSlots; ++s)
      if (!used[s]) feature[s] = 0;
  }
};

struct ParticleInit {
  Vec3 position, velocity, spin;
  double radius = 0;
  double density = 0;
  std::uint64_t id = 0;
  std::int32_t size_class = 0;
};

struct Particles {
  std::vector<Vec3> x, v, w;  // position (m), velocity (m/s), angular velocity (rad/s)
  std::vector<Load> load;     // contact loads of the current step
  std::vector<double> radius, sqrt_radius, inv_mass, inv_inertia;
  std::vector<std::uint64_t> id;
  std::vector<std::int32_t> size_class;
  std::vector<std::uint8_t> deck_touches;  // number of deck features touched this step
  std::vector<DeckHistory> deck_history;

  std::size_t size() const { return x.size(); }

  void add(const ParticleInit& p) {
    const double r = p.radius;
    const double mass = p.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    x.push_back(p.position);
    v.push_back(p.velocity);
    w.push_back(p.spin);
    load.emplace_back();
    radius.push_back(r);
    sqrt_radius.push_back(std::sqrt(r));
    inv_mass.push_back(1.0 / mass);
    inv_inertia.push_back(1.0 / (0.4 * mass * r * r));
    id.push_back(p.id);
    size_class.push_back(p.size_class);
    deck_touches.push_back(0);
    deck_history.emplace_back();
  }

  double mass(std::size_t i) const { return 1.0 / inv_mass[i]; }

  template <class Fn>
  void for_each_array(Fn&& fn) {
    fn(x);
    fn(v);
    fn(w);
    fn(load);
    fn(radius);
    fn(sqrt_radius);
    fn(inv_mass);
    fn(inv_inertia);
    fn(id);
    fn(size_class);
    fn(deck_touches);
    fn(deck_history);
  }

  /// Applies a permutation: new slot k takes old slot order[k].
  /// Slots beyond order.size() are dropped. `scratch` is working memory the caller keeps: a screen
  /// reorders every ~100 steps, and a fresh copy of each array each time cost the allocation and the
  /// page faults of its first touch (~1.5 % of a base-case step).
  void permute(std::span<const std::uint32_t> order, std::vector<std::byte>& scratch) {
    for_each_array([&](auto& a) {
      using T = typename std::decay_t<decltype(a)>::value_type;
      static_assert(std::is_trivially_copyable_v<T>, "arrays are reordered as bytes");
      const std::size_t bytes = a.size() * sizeof(T);
      if (scratch.size() < bytes) scratch.resize(bytes);
      if (bytes > 0) std::memcpy(scratch.data(), a.data(), bytes);
      a.resize(order.size());
      // Element by element through memcpy: the bytes carry no alignment (Load is 64-byte aligned).
      const std::byte* from = scratch.data();
      for (std::size_t k = 0; k < order.size(); ++k)
        std::memcpy(static_cast<void*>(&a[k]), from + std::size_t{order[k]} * sizeof(T), sizeof(T));
    });
  }
  void permute(std::span<const std::uint32_t> order) {
    std::vector<std::byte> scratch;
    permute(order, scratch);
  }

  /// Removes the slots flagged in `remove` (keeping the order of the rest).
  void compact(std::span<const std::uint8_t> remove) {
    for_each_array([&](auto& a) {
      std::size_t out = 0;
      for (std::size_t k = 0; k < a.size(); ++k)
        if (!remove[k]) a[out++] = a[k];
      a.resize(out);
    });
  }
};

}  // namespace sift::dem
