#pragma once
// The DEM step loop: spheres with the contact law of the reference paper (eqs. 1-4) against each other
// and against a deck, integrated with velocity Verlet for translation and rotation.
//
// Parallel design: the particle slots (sorted by cell, Y slowest) are cut into one contiguous range per
// thread of --threads. A range's pass computes the pairs listed in the rows of its own i and writes both
// spheres' loads directly when j is in its range; loads on the few j outside it (pairs across slab
// boundaries) go to the range's small ghost buffer, added in a fixed order after the loop. No atomics, no
// data races, and bit-identical results for a given thread count. The ranges run on a team of OS threads
// that the pacer sizes from the step times (thread_pacer.hpp): fewer than the ranges on busy cores, with
// the same results.
// The force evaluation is two passes, private to the engine: the pair pass (dem/src/pair_pass.hpp) and
// the deck pass (dem/src/deck_pass.hpp), both resolving contacts in SIMD batches with the one kernel of
// contact_law.hpp.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include "sift/dem/blow_up.hpp"
#include "sift/dem/contact_law.hpp"
#include "sift/dem/deck.hpp"
#include "sift/dem/deck_motion.hpp"
#include "sift/dem/neighbor_list.hpp"
#include "sift/dem/particles.hpp"
#include "sift/dem/thread_pacer.hpp"

namespace sift::dem {

struct OverlapWatch;  // dem/src/overlap_watch.hpp
class SlabDecomposition;

struct EngineConfig {
  ContactLaw pair_law;      // particle-particle
  ContactLaw deck_law;      // particle-deck
  Vec3 gravity;             // m/s^2, in the deck frame (tilted by the incline)
  double time_step = 1e-6;  // s
  double skin = 1e-3;       // m
  Periodicity box;          // periodic lengths in X and Y (0: open)
  DeckMotion motion;
  Vec3 deck_origin;  // where the deck frame's origin sits in the engine frame (deck at rest)
  int threads = 1;   // slot ranges of the passes: the results are bit-identical for a given count
  // OS threads that run the ranges: 0 lets the engine choose from the measured step times, fewer on a
  // machine whose cores are busy with other work (thread_pacer.hpp); 1..threads: always that many
  // (benchmarks of a thread count, tests). A performance setting only: results do not depend on it.
  int team_threads = 0;
  // Pruned pair list: between rebuilds of the Verlet list, the force pass tests only the pairs that were
  // within a thin inner skin of touching when the pruned list was last made, and remakes it when some
  // sphere may have crossed half that skin; the skin is sized so that this happens about every
  // prune_interval steps. 0 tests every Verlet pair every step. A performance setting only: results are
  // bit for bit the same for any value.
  int prune_interval = 16;
  // No particle-particle contacts at all: no neighbour list, no pair search and no pair forces, only the
  // deck and gravity. For spheres that must not interact (the passage probe, whose pair law is identically
  // zero anyway): each sphere then moves exactly as it would alone, and a step costs O(live spheres)
  // however many share the engine or where they are. Off by default (the full simulation).
  bool skip_pairs = false;
  // The fastest impact the case declares (m/s): contacts may overlap as deep as such an impact of their
  // heaviest loading body can push them before the run is stopped (blow_up.hpp); 0: a fixed 30 % of the
  // smaller radius.
  double max_impact_speed = 0;
};

struct StepCounts {
  std::int64_t pair_contacts = 0;  // touching pairs in the last force evaluation
  std::int64_t deck_contacts = 0;  // touching (sphere, deck feature) couples
};

/// Per-sphere work of the caller's that runs inside a step's force pass (a screen's bookkeeping):
/// f(range, lo, hi) is called once for every slot range, on the thread that has just computed the forces
/// of the range's own slots [lo, hi), before the next range's. Positions, velocities (half a step
/// behind), time and max_speed() are the step's; the loads are not complete yet (the ghost shares come
/// after the pass), so f must not read them. f may write only range-private memory (no sphere, no
/// engine call that changes it) and must not throw. Running there, rather than in a parallel pass of its
/// own after the step, saves a fork and join per step and finds the range's spheres in the core's cache.
using RangeTask = std::function<void(int range, std::size_t lo, std::size_t hi)>;

class Engine {
 public:
  Engine(const EngineConfig& config, Deck deck);
  ~Engine();
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  /// Adds a sphere (the neighbour list is rebuilt before the next force evaluation).
  void add(const ParticleInit& p);
  /// Marks slot i as gone: it takes no further part and its slot is reclaimed at the next rebuild.
  void remove(std::size_t i);
  bool alive(std::size_t i) const { return i < owned_ && !dead_[i]; }
  std::size_t live_count() const { return owned_ - dead_count_; }
  /// Slots [0, owned_count()) are this engine's spheres; a decomposed engine holds its ghosts after them.
  std::size_t owned_count() const { return owned_; }

  /// Makes this engine one part of a decomposition along Y (slab_decomposition.hpp): it then holds the
  /// spheres of its slab and mirrors its neighbours' near its edges; every step and rebuild is collective
  /// over the parts. Set before the first step, with the spheres of any part added to any engine (they
  /// move to their owners at the first rebuild). `d` must outlive the engine's steps.
  void set_decomposition(SlabDecomposition* d) {
    slabs_ = d;
    dirty_ = true;
  }

  /// Advances by one time step. Afterwards velocities lag half a step behind the positions (leapfrog
  /// form of velocity Verlet) until synchronize(); positions, loads and counts are current. Throws
  /// BlowUp (blow_up.hpp) at a non-finite state or at an overlap beyond kBlowUpOverlapFraction of the
  /// smaller radius; the engine is not to be stepped again after that. `after_forces`, when given, runs
  /// on every slot range inside the step's last force pass (RangeTask above).
  void step(const RangeTask& after_forces = {});
  /// Completes the velocities (the pending half kick); the next step then starts with a half kick.
  void synchronize();
  /// Runs `steps` steps and synchronizes the velocities.
  void run(std::int64_t steps) {
    for (std::int64_t k = 0; k < steps; ++k) step();
    synchronize();
  }
  /// Rebuilds the neighbour list now (sorting and compacting slots). Checkpoints call it so that a
  /// resumed run continues from exactly the same lists as the uninterrupted one.
  void rebuild();

  const Particles& particles() const { return particles_; }
  /// Direct access for setting up states (tests, `sift contact`); call rebuild() after moving spheres.
  Particles& mutable_particles() {
    synchronize();
    return particles_;
  }
  const Deck& deck() const { return deck_; }
  const EngineConfig& config() const { return config_; }
  double time() const { return time_; }
  std::int64_t step_count() const { return steps_; }
  void set_clock(double time, std::int64_t steps) {
    time_ = time;
    steps_ = steps;
  }
  /// Between steps: change the time step, gravity or the deck motion (e.g. settle, then vibrate).
  void set_time_step(double dt) {
    synchronize();
    config_.time_step = dt;
  }
  void set_gravity(const Vec3& g) {
    synchronize();
    config_.gravity = g;
  }
  /// A performance setting (see EngineConfig::prune_interval): changes no result.
  void set_prune_interval(int steps) { config_.prune_interval = steps; }
  void set_motion(const DeckMotion& m) {
    synchronize();
    config_.motion = m;
    forces_valid_ = false;
  }
  StepCounts counts() const { return counts_; }
  /// The deck's displacement s(t) from its rest position.
  Vec3 deck_displacement() const { return config_.motion.displacement(time_); }
  Vec3 deck_velocity() const { return config_.motion.velocity(time_); }
  /// Where the deck frame's origin is now in the engine frame: a sphere at x is at x - deck_shift() in
  /// the deck's frame, as the deck pass sees it.
  Vec3 deck_shift() const { return deck_displacement() + config_.deck_origin; }
  /// The hole under sphere i (PerforatedDeck::hole_at's index, -1 over solid plate) as the last force
  /// pass's deck contacts looked it up, so that a screen's bookkeeping need not look it up again. Valid
  /// for a live own sphere within the deck's reach (the deck's within_reach at x - deck_shift()), after
  /// the step or in its RangeTask; kHoleNotLooked where the deck pass did not look (deck_touch.hpp).
  std::int64_t deck_hole(std::size_t i) const { return deck_hole_[i]; }
  std::size_t neighbor_builds() const { return list_.builds(); }
  /// Top speed of any sphere in the last step's drift (m/s): none moved more than max_speed() * dt in it.
  double max_speed() const { return max_speed_; }
  /// How often the pruned pair list was made (see EngineConfig::prune_interval).
  std::int64_t prunings() const { return prunings_; }
  std::size_t neighbor_pairs() const { return list_.pairs(); }
  /// Runs `task` on every slot range of the force pass between steps, on the step's team of threads,
  /// with the ranges and bounds step() gives it (for a caller that cannot run it inside the step: a
  /// decomposed screen hands attempt states over first). Each thread then reads what its own core's cache
  /// holds from the force pass (ranges cut for the bookkeeping's own balance measured ~4 % slower at 2
  /// threads, docs/performance.md).
  void run_task(const RangeTask& task) const;
  /// OS threads running the ranges in the last step (the pacer's choice, EngineConfig::team_threads), and
  /// how many steps ran on all config().threads of them.
  int team_threads() const { return team_; }
  const ThreadPacer& pacer() const { return pacer_; }
  /// The force pass's work on slot i as of the last rebuild, in list entries (4 per sphere, 1 per list
  /// entry it heads, 8 per deck feature it touches): what the thread ranges and a decomposed screen's
  /// slab edges are balanced by.
  std::uint64_t work(std::size_t i) const;
  std::size_t memory_bytes() const;

  /// The complete dynamic state (clock, particles with their loads and deck histories, pair histories),
  /// taken right after a rebuild so that a restored engine continues bit for bit as this one does.
  /// A decomposed engine's save is collective and writes the whole bed on part 0 only (nothing on the
  /// others), in the same layout: the spheres of part 0, then part 1, ... Any engine, decomposed over any
  /// number of parts or not, loads it (each part keeps the spheres of its slab); on the layout that saved
  /// it the run continues bit for bit (docs/parallel.md, "Checkpoints").
  void save(class StateWriter& out);
  void load(class StateReader& in);

 private:
  struct ThreadScratch;  // per slot range: the working memory of the two force passes (engine.cpp)
  // Per slot range: what its share of a pass found, combined in range order after the pass.
  struct RangeOut {
    int stale = 0, broken = 0;  // drift: a sphere beyond the list's skin; a non-finite state
    double max_v2 = 0;          // drift: top squared speed, m^2/s^2
    StepCounts counts;          // force pass
  };
  void advance(const RangeTask& after_forces);  // one step, on team_ threads
  void compute_forces(const RangeTask& after_forces = {});
  template <class D>
  void compute_forces_with(const D& deck, const RangeTask& after_forces);
  template <class D>
  StepCounts force_pass(ThreadScratch& s, std::size_t lo, std::size_t hi, const D& deck, double prune_skin);
  void kick(std::size_t lo, std::size_t hi, double h);
  // Blow-ups (blow_up.hpp): stop with what the engine knows of the sphere(s).
  BlowUpFacts facts_of(std::size_t slot) const;
  [[noreturn]] void throw_non_finite() const;
  [[noreturn]] void throw_overlap(const OverlapWatch& w) const;
  // Slots [range_begin(t), range_begin(t + 1)) are thread t's in the force pass; the split is made at
  // each rebuild from each sphere's work (set_ranges), so it is a function of the state alone and the
  // results stay bit-identical for a thread count. Passes whose results do not depend on the split (the
  // kick and drift, one sphere at a time) cut the slots evenly instead.
  std::size_t range_begin(int t) const {
    return ranges_.size() == static_cast<std::size_t>(threads_) + 1 && ranges_.back() == particles_.size()
               ? ranges_[t]
               : even_begin(t);
  }
  std::size_t even_begin(int t) const { return owned_ * t / threads_; }
  // Where range t's own spheres begin: a RangeTask's bounds (the ghosts, after owned_, are not its).
  std::size_t own_begin(int t) const { return std::min(range_begin(t), owned_); }
  void rebuild_decomposed(bool carry_list = true);
  void set_heaviest();
  void set_ranges();

  EngineConfig config_;
  Deck deck_;
  Particles particles_;
  NeighborList list_;
  std::vector<NeighborList::TouchingPair> carried_;  // scratch: histories carried through a rebuild
  std::vector<std::uint8_t> dead_;
  std::size_t dead_count_ = 0;
  bool dirty_ = true;             // structure changed: rebuild before the next force evaluation
  bool forces_valid_ = false;     // loads belong to the current positions
  bool pruned_valid_ = false;     // the threads' pruned lists belong to the current Verlet list
  double heaviest_inv_mass_ = 0;  // 1 / the heaviest sphere's mass, as of the last rebuild (blow-up limits)
  double drift_since_prune_ = 0;  // m, bound on any sphere's displacement since they were made
  double inner_skin_ = 0;         // m, of the pruned lists
  double max_speed_ = 0;          // m/s, top speed in the last drift
  std::int64_t prunings_ = 0;
  bool synced_ = true;  // velocities are at the same time as the positions (no pending half kick)
  int threads_ = 1;
  double time_ = 0;
  std::int64_t steps_ = 0;
  StepCounts counts_;

  ThreadPacer pacer_{1};
  int team_ = 1;  // OS threads of the current step
  std::vector<ThreadScratch> scratch_;
  std::vector<RangeOut> range_out_;
  std::vector<std::uint32_t> order_, new_of_old_;
  std::vector<std::byte> permute_scratch_;  // Particles::permute's, kept from rebuild to rebuild
  std::vector<std::int64_t> deck_hole_;     // per slot, written by the deck pass (deck_hole())
  std::vector<std::size_t> ranges_;         // threads_ + 1 slot bounds of the force pass (set_ranges)
  std::size_t owned_ = 0;                   // slots from here on are ghosts
  SlabDecomposition* slabs_ = nullptr;
  std::vector<IdPair> id_pairs_;       // scratch: histories carried through a decomposed rebuild
  std::vector<ParticleInit> pending_;  // added to a decomposed engine, joining at the next rebuild
};

}  // namespace sift::dem
