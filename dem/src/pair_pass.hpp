#pragma once
// The pair half of the engine's force evaluation (private to the engine): one thread's share of the
// particle-particle contacts, found in the neighbour list, resolved by the SIMD contact kernel and added
// to the spheres' loads. docs/architecture.md, "The step loop".
#include <cstdint>
#include <vector>

#include "contact_batch.hpp"
#include "overlap_watch.hpp"
#include "sift/dem/neighbor_list.hpp"
#include "sift/dem/particles.hpp"

namespace sift::dem {

/// One thread's working memory for the pair pass, kept between steps so that no step allocates.
struct PairScratch {
  // Ghost loads: the sorted slots outside the thread's range that its pairs touch, and their loads, added
  // to the spheres in a fixed order after the pass (no atomics, bit-identical for a thread count).
  std::vector<std::uint32_t> ghost_slot;
  std::vector<Load> ghost_load;
  std::vector<std::uint32_t> pruned;  // list entries of the thread's rows that may touch soon

  struct CandidateChunk {  // the touching test of a run of list entries, done in SIMD lanes
    static constexpr int kSize = 512;
    alignas(64) double dx[kSize], dy[kSize], dz[kSize];  // x_i - x_j (minimum image)
    alignas(64) double r2[kSize], reach[kSize];
    alignas(64) std::uint32_t k[kSize];  // list entries
    alignas(64) std::uint8_t touches[kSize], near[kSize];
    alignas(64) std::int32_t hit[kSize];  // the touching ones, in order
  } chunk;
  struct Queue {  // pairs found touching, with what the batch needs besides the law
    static constexpr int kCapacity = ContactBatch::kCapacity;
    alignas(64) std::uint32_t k[kCapacity], i[kCapacity], j[kCapacity];  // list entry, spheres
    alignas(64) double dx[kCapacity], dy[kCapacity], dz[kCapacity];      // separation x_i - x_j
    alignas(64) double r2[kCapacity], reach[kCapacity];                  // |d|^2, R_i + R_j
    alignas(64) double wx[kCapacity], wy[kCapacity], wz[kCapacity];      // R_i w_i + R_j w_j
  } queue;
  ContactBatch batch;
  OverlapWatch deepest;  // of this pass, beyond the blow-up limit

  /// Finds the ghost slots of the thread's rows [lo, hi) in a freshly built list.
  void find_ghosts(const NeighborList& list, std::size_t lo, std::size_t hi);
  std::size_t memory_bytes() const;
};

/// The particle-particle contacts of the spheres in slots [lo, hi): every list entry (i, j) of those rows
/// that touches is resolved with `law` and its load added to i and to j (j's own slot if j < hi, else
/// its ghost). Dead spheres need no test: they are parked far from everything and never touch.
struct PairPass {
  Particles& particles;
  NeighborList& list;
  Periodicity box;
  const ContactLaw& law;
  double dt;
  std::size_t owned;  // slots from here on are ghosts (slab_decomposition.hpp)

  /// The candidates are the thread's pruned list, or, with prune_skin >= 0, all its entries of the
  /// Verlet list, of which those closer than R_i + R_j + prune_skin make the new pruned list. The touching
  /// pairs come in the same order either way (ascending entry), so pruning changes no result, not even in
  /// the last bit. Returns the number of touching pairs listed under own spheres (a pair across a slab
  /// edge is listed on both parts, under the same sphere: it counts on one).
  std::int64_t run(PairScratch& s, std::size_t lo, std::size_t hi, double prune_skin) const;

 private:
  // Resolves the first `count` queued pairs of the rows [lo, hi).
  void flush(PairScratch& s, int count, std::size_t lo, std::size_t hi) const;
};

}  // namespace sift::dem
