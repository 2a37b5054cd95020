#pragma once
// The full DEM of a vibrating screen (fidelity 3): particles fed above the feed zone at a mass rate,
// sieved by the perforated, inclined, vibrating deck, leaving as undersize (through an aperture) or
// oversize (over the discharge end); every attempt recorded. Writes run.h5 with snapshots, events,
// per-class summary and checkpoints, and resumes from the last checkpoint bit for bit.
//
// Over parts (MPI ranks; docs/parallel.md, "One screen over ranks"): the deck is cut into slabs along the
// flow, one per part. Part 0 owns the feed zone: it draws the feed, numbers the spheres and writes the run
// file; every part watches the attempts of its own spheres and records those that leave from its slab;
// events, snapshots and the summary are gathered on part 0 in a fixed order, and a sphere's attempt state
// moves with it. The slab edges follow the bed's work. Checkpoints are layout-free.
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "sift/core/case.hpp"
#include "sift/core/events.hpp"
#include "sift/dem/attempt_tracker.hpp"
#include "sift/dem/engine.hpp"
#include "sift/dem/slab_decomposition.hpp"
#include "sift/dem/stop_rule.hpp"
#include "sift/dem/transport.hpp"
#include "sift/io/run_file.hpp"

namespace sift::dem {

struct Progress {
  double time_s, end_time_s;
  std::size_t on_deck;
  std::int64_t passed, oversize, fed;
};

class ScreenSimulation {
 public:
  /// `transport`: the parts of a decomposed run (null or one part: the whole deck here). Throws
  /// core::InputError when the deck cannot hold that many slabs.
  ScreenSimulation(const core::Case& c, int threads, std::uint64_t seed, Transport* transport = nullptr);
  ~ScreenSimulation();

  /// Advances to `end_time`, writing events, snapshots and checkpoints to `out` as the case asks.
  /// Collective over the parts; `out` is part 0's (null on the others). With the case's stop rule on
  /// (run.stop_when_ci_pp), it may end earlier, at a checkpoint inside the steady window: that
  /// checkpoint's file is marked stopped (RunFileWriter::mark_stopped) and stopped_by_rule() is true.
  /// A resumed run whose file is marked stopped is not continued: only its closing writes (last snapshot,
  /// open attempts) are made again, as they were; a resumed run not stopped rebuilds the rule's window
  /// from the file's rows once, here.
  void run_to(double end_time, core::RunFileWriter* out,
              const std::function<void(const Progress&)>& progress);

  /// Whether the last run_to() ended at a checkpoint by the stop rule, and what the rule found at the
  /// last checkpoint it was checked at (part 0's; default on the others).
  bool stopped_by_rule() const { return stopped_by_rule_; }
  const StopVerdict& last_stop_verdict() const { return stop_verdict_; }

  /// Checkpoint state (engine + feed + tracker + counters) and its restore. Collective over the parts:
  /// save() gives the whole state on part 0 (its bytes on the others mean nothing) and load() takes the
  /// bytes on part 0 (every part's argument is replaced by part 0's).
  std::vector<std::byte> save();
  void load(std::span<const std::byte> state);

  const Engine& engine() const { return engine_; }
  double time() const { return engine_.time(); }
  /// Per class, over all parts (collective): part 0's is the run's.
  std::vector<core::ClassSummary> summary();
  /// Sum over the steps run by this object of the spheres in the system (its cost measure), over all
  /// parts (collective).
  std::int64_t particle_steps();
  /// Part 0 of one part, or of a decomposed run.
  bool root() const { return !slabs_ || slabs_->rank() == 0; }
  /// The slab edges along Y (m, engine frame): empty for an undivided run.
  std::vector<double> slab_bounds() const { return slabs_ ? slabs_->bounds() : std::vector<double>{}; }
  /// The force-pass work of this part's spheres over the mean of all parts (collective; 1 undivided).
  double load_imbalance();

 private:
  void feed_batch();
  void prepare_outflow();
  void observe_range(int range, std::size_t lo, std::size_t hi);
  void take_outflow();
  void hand_over_attempts();
  void balance();
  std::vector<double> even_bounds(int parts) const;
  void write_snapshot(core::RunFileWriter* out);
  void flush_events(core::RunFileWriter* out);
  /// Writes a checkpoint; with `may_stop`, first applies the stop rule and returns whether it ends the
  /// run here (then the checkpoint is marked stopped). Collective.
  bool checkpoint(core::RunFileWriter* out, bool may_stop);

  core::Case case_;
  std::unique_ptr<SlabDecomposition> slabs_;  // null: undivided
  Engine engine_;
  std::size_t handed_builds_ = 0;     // the engine's neighbour builds whose migrations were handed over
  double feed_end_y_ = 0, halo_ = 0;  // m: where the feed zone ends (with a sphere), the slab halo
  PerforatedDeck deck_;
  AttemptTracker tracker_;
  std::mt19937_64 rng_;
  std::vector<double> class_mass_;     // kg per particle of each class
  std::vector<double> number_weight_;  // relative number frequency of each class in the feed

  struct Counters {
    double feed_debt_kg = 0;  // mass owed to the feed (rate x time - fed so far)
    std::uint64_t next_id = 0;
  } counters_;
  std::vector<std::int64_t> fed_, under_, over_;  // per class
  std::vector<double> fed_time_;                  // per particle id

  std::vector<core::AttemptEvent> attempts_buf_;
  std::vector<core::OutflowEvent> outflow_buf_;
  std::vector<core::FeedEvent> feed_buf_;
  std::vector<std::size_t> leaving_;
  struct Leaving {
    std::size_t slot;
    core::OutflowKind kind;
    double y;  // deck frame, m
  };
  struct ThreadBuffers {  // what one slot range of observe_range() found
    std::vector<core::AttemptEvent> attempts;
    std::vector<Leaving> leaving;
    std::vector<std::uint32_t> near;  // slots near enough to the deck to be looked at
  };
  std::vector<ThreadBuffers> thread_buf_;
  std::int64_t resumed_step_ = -1;   // the step a resumed run restarted from (its checkpoint exists)
  std::int64_t particle_steps_ = 0;  // this part's live spheres summed over its steps
  // The stop rule's window (part 0, which holds every event once flushed; null while the rule is off).
  std::unique_ptr<StopWindow> stop_window_;
  StopVerdict stop_verdict_;
  bool stopped_by_rule_ = false;
  bool stop_window_resumed_ = false;  // a resumed run's window was read back from its file
};

/// Feed batches are released at this interval (s): frequent enough to look continuous to the bed,
/// rare enough that each insertion (and its neighbour-list rebuild) is cheap.
inline constexpr double kFeedInterval = 0.005;

}  // namespace sift::dem
