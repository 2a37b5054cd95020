#include "sift/dem/engine.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>

#include "deck_pass.hpp"
#include "pair_pass.hpp"
#include "range_team.hpp"
#include "sift/core/errors.hpp"
#include "sift/dem/blow_up.hpp"
#include "sift/dem/slab_decomposition.hpp"
#include "sift/dem/state_io.hpp"

namespace sift::dem {

struct Engine::ThreadScratch {
  PairScratch pair;
  DeckScratch deck;
};

Engine::~Engine() = default;
Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;

Engine::Engine(const EngineConfig& config, Deck deck) : config_(config), deck_(deck) {
#ifdef _OPENMP
  threads_ = std::max(1, config.threads);
  omp_set_dynamic(0);  // the team the pacer asks for, not fewer (results would not change, the timing would)
#else
  threads_ = 1;
#endif
  config_.threads = threads_;
  config_.team_threads = std::clamp(config.team_threads, 0, threads_);
  pacer_ = ThreadPacer(threads_, config_.team_threads);
  team_ = pacer_.team();
  scratch_.resize(threads_);
  range_out_.resize(threads_);
}

void Engine::add(const ParticleInit& p) {
  if (slabs_) {  // ghosts fill the slots after the own ones until the rebuild, which takes it in
    ParticleInit q = p;
    if (!synced_) q.velocity -= (0.5 * config_.time_step) * config_.gravity;
    pending_.push_back(q);
    dirty_ = true;
    return;
  }
  particles_.add(p);
  ++owned_;
  // Between steps velocities lag half a step (leapfrog) and the next step kicks by a whole dt: a sphere
  // added then gets its velocity of half a step earlier, v - g dt/2 in free flight (it is added without
  // contacts), so that it moves exactly as one present from the start would.
  if (!synced_) particles_.v.back() -= (0.5 * config_.time_step) * config_.gravity;
  config_.box.wrap_position(particles_.x.back());
  dead_.push_back(0);
  dirty_ = true;
}

void Engine::remove(std::size_t i) {
  if (i >= owned_ || dead_[i]) return;
  dead_[i] = 1;
  ++dead_count_;
  // Park it far below everything, apart from other parked ones, so no pair can touch it until its slot
  // is reclaimed at the next rebuild.
  particles_.x[i] = {0.0, 0.0, -1e3 - 10.0 * static_cast<double>(i)};
  particles_.v[i] = particles_.w[i] = {};
  particles_.load[i].clear();
  particles_.deck_touches[i] = 0;
}

void Engine::rebuild() {
  if (slabs_) {
    rebuild_decomposed();
    return;
  }
  if (config_.skip_pairs) {  // no list: only reclaim the dead slots, in place and in order
    particles_.compact(dead_);
    owned_ = particles_.size();
    dead_.assign(particles_.size(), 0);
    dead_count_ = 0;
    dirty_ = false;
    set_ranges();
    set_heaviest();
    return;
  }
  const std::size_t n = particles_.size();
  const std::size_t live = n - dead_count_;
  list_.spatial_order(particles_, dead_, config_.box, config_.skin, order_);
  new_of_old_.assign(n, NeighborList::kRemoved);
  for (std::size_t k = 0; k < live; ++k) new_of_old_[order_[k]] = static_cast<std::uint32_t>(k);
  order_.resize(live);  // dead slots were sorted last: drop them
  particles_.permute(order_, permute_scratch_);
  owned_ = live;
  dead_.assign(live, 0);
  dead_count_ = 0;
  list_.touching_pairs(carried_);  // the histories to carry, before the list is rebuilt
  list_.build(particles_, config_.box, config_.skin, team_);
  list_.restore_pairs(carried_, new_of_old_);

  set_ranges();
  set_heaviest();
  // Ghost slots per thread: the j outside the thread's range that its pairs reach.
  run_ranges(threads_, team_,
             [&](int t) { scratch_[t].pair.find_ghosts(list_, range_begin(t), range_begin(t + 1)); });
  dirty_ = false;
  pruned_valid_ = false;  // entries are numbered anew
}

// A part of a decomposed engine (slab_decomposition.hpp): histories are carried by particle id, the
// ghosts are dropped, spheres change owner, the own ones are sorted by cell, the new ghosts are mirrored
// after them, and the list is built over both (without ghost-ghost pairs).
void Engine::rebuild_decomposed(bool carry_list) {
  if (config_.skip_pairs) throw core::RuntimeFailure("a decomposed engine needs its pair list (skip_pairs)");
  if (carry_list) {  // else id_pairs_ holds the histories already (a checkpoint being loaded)
    list_.touching_pairs(carried_);
    id_pairs_.clear();
    for (const auto& e : carried_) id_pairs_.push_back({particles_.id[e.i], particles_.id[e.j], e.xi});
  }
  particles_.for_each_array([&](auto& a) { a.resize(owned_); });  // the ghosts go
  if (dead_.size() == owned_) particles_.compact(dead_);
  for (const ParticleInit& q : pending_) {
    particles_.add(q);
    config_.box.wrap_position(particles_.x.back());
  }
  pending_.clear();
  slabs_->migrate(particles_, id_pairs_);
  list_.spatial_order(particles_, {}, config_.box, config_.skin, order_);
  particles_.permute(order_, permute_scratch_);
  owned_ = particles_.size();
  slabs_->mirror(particles_, config_.skin);
  dead_.assign(owned_, 0);
  dead_count_ = 0;
  list_.build(particles_, config_.box, config_.skin, team_, owned_);
  list_.restore_pairs_by_id(id_pairs_, particles_.id);
  set_ranges();
  set_heaviest();
  run_ranges(threads_, team_,
             [&](int t) { scratch_[t].pair.find_ghosts(list_, range_begin(t), range_begin(t + 1)); });
  dirty_ = false;
  pruned_valid_ = false;
}

std::uint64_t Engine::work(std::size_t i) const {
  constexpr std::uint64_t kSphere = 4, kDeckTouch = 8;  // relative to one list entry
  const auto offsets = list_.offsets();
  const bool listed = offsets.size() == particles_.size() + 1;
  return kSphere + (listed ? offsets[i + 1] - offsets[i] : 0) + kDeckTouch * particles_.deck_touches[i];
}

// The heaviest sphere there is now (on every part of a decomposition, so that the blow-up limits do not
// depend on the layout): what can load a sphere lying on the deck. A rebuild follows every add and load.
void Engine::set_heaviest() {
  double heaviest = 0;
  for (double inv : particles_.inv_mass) heaviest = std::max(heaviest, inv > 0 ? 1.0 / inv : 0.0);
  if (slabs_) heaviest = slabs_->transport().max(heaviest);
  heaviest_inv_mass_ = heaviest > 0 ? 1.0 / heaviest : 0.0;
}

// The force pass costs a sphere more the more list entries it heads and deck features it touches: a
// deep bed at the feed end is pair work, the thin bed at the discharge deck work. Equal slot counts left
// one thread waiting for the other a tenth of the time in a screen run (docs/performance.md).
void Engine::set_ranges() {
  ranges_.assign(static_cast<std::size_t>(threads_) + 1, 0);
  const std::size_t n = particles_.size();
  ranges_.back() = n;
  if (threads_ == 1 || n == 0) return;
  std::uint64_t total = 0;
  auto cost = [&](std::size_t i) { return work(i); };
  for (std::size_t i = 0; i < n; ++i) total += cost(i);
  std::uint64_t sum = 0;
  int t = 1;
  for (std::size_t i = 0; i < n && t < threads_; ++i) {
    sum += cost(i);
    while (t < threads_ &&
           sum * static_cast<std::uint64_t>(threads_) >= total * static_cast<std::uint64_t>(t))
      ranges_[static_cast<std::size_t>(t++)] = i + 1;
  }
  for (; t < threads_; ++t) ranges_[static_cast<std::size_t>(t)] = n;
}

namespace {
// A Vec3 read by component: GCC's vectoriser takes three double loads, where a whole-struct copy stops it.
inline Vec3 read(const Vec3& a) {
  return {a.x, a.y, a.z};
}
// And written so (the same access path as read(): the vectoriser then sees that a load's read and its
// clearing are the same memory).
inline void write(Vec3& a, const Vec3& b) {
  a.x = b.x;
  a.y = b.y;
  a.z = b.z;
}
// One sphere's kick by h with its contact load and gravity: velocity, spin, and the capped rolling moment.
// The step's fused pass and synchronize() both use it. By value (no address taken), so that the fused
// pass's locals stay registers in its SIMD lanes.
struct Kicked {
  Vec3 v, w;
};
inline Kicked kicked(Vec3 v, Vec3 w, Vec3 force, Vec3 torque, double rolling, double inv_mass,
                     double inv_inertia, const Vec3& g, double h) {
  v += h * (force * inv_mass + g);
  w += (h * inv_inertia) * torque;
  return {v, rolled_spin(w, rolling, inv_inertia, h)};
}

// What one range of the fused kick-drift found: a sphere beyond the list's skin, a non-finite state, and
// the top squared speed (m^2/s^2).
struct DriftOut {
  int stale = 0, broken = 0;
  double max_v2 = 0;
};

// The fused kick-drift of slots [lo, hi) (Engine::advance). The arrays are restrict parameters, which GCC
// honours (as locals of a lambda they left the loop needing run-time alias tests), and the loop has no
// branch, so it runs in SIMD lanes. kAllBuilt: every slot has a build position, and the list's
// displacement test is spelt out inline; else it is asked per slot (the list-less and ghost cases).
template <bool kAllBuilt>
DriftOut kick_drift(std::size_t lo, std::size_t hi, double kick, double dt, Vec3 g, Periodicity box,
                    Vec3* __restrict x, Vec3* __restrict v, Vec3* __restrict w, Load* __restrict load,
                    const double* __restrict inv_mass, const double* __restrict inv_inertia,
                    const std::uint8_t* __restrict dead, const Vec3* __restrict xb,
                    const NeighborList& list) {
  const double too_far2 = list.half_skin_squared();
  int st = 0, bad = 0;
  // The top squared speed as the largest bit pattern: for doubles >= 0 the patterns order as the values
  // do, and an integer max vectorises where a floating one (NaN rules) does not. A NaN is caught by `bad`
  // before the top speed is used. (No `omp simd`: it turned the loop's Vec3 locals into per-lane arrays
  // in memory, which GCC then would not vectorise.)
  std::uint64_t mv = 0;
  // A dead sphere has no velocity, spin or load, and is kicked by 0.
  for (std::size_t i = lo; i < hi; ++i) {
    const bool live = dead[i] == 0;
    const double h = live ? kick : 0.0;
    Load& l = load[i];
    const Kicked k = kicked(read(v[i]), read(w[i]), read(l.force), read(l.torque), l.rolling, inv_mass[i],
                            inv_inertia[i], g, h);
    write(v[i], k.v);
    write(w[i], k.w);
    write(l.force, {});  // consumed: the force pass adds into cleared loads
    write(l.torque, {});
    l.rolling = 0.0;
    const Vec3 xi = box.wrapped(read(x[i]) + dt * k.v);
    write(x[i], xi);
    bool moved = false;
    if constexpr (kAllBuilt)
      moved = norm2(box.wrap(xi - read(xb[i]))) > too_far2;
    else
      moved = list.moved_too_far(i, xi, box);
    st |= (live & moved) ? 1 : 0;
    const double v2 = norm2(k.v);
    // Non-finite (NaN or infinite) velocity or spin; the position follows the velocity.
    bad |= (v2 + norm2(k.w) <= std::numeric_limits<double>::max()) ? 0 : 1;
    mv = std::max(mv, std::bit_cast<std::uint64_t>(v2));
  }
  return {st, bad, std::bit_cast<double>(mv)};
}
}  // namespace

void Engine::kick(std::size_t lo, std::size_t hi, double h) {
  auto& p = particles_;
  for (std::size_t i = lo; i < hi; ++i)
    if (!dead_[i]) {
      const Load& l = p.load[i];
      const Kicked k = kicked(p.v[i], p.w[i], l.force, l.torque, l.rolling, p.inv_mass[i], p.inv_inertia[i],
                              config_.gravity, h);
      p.v[i] = k.v;
      p.w[i] = k.w;
    }
}

void Engine::step(const RangeTask& after_forces) {
  // The pacer picks the team of OS threads that run the slot ranges from the step times (a performance
  // choice only: the results are those of threads_ ranges whatever it picks).
  team_ = pacer_.team();
  if (!pacer_.adaptive()) {  // one thread, or a fixed team: nothing to time
    advance(after_forces);
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  advance(after_forces);
  pacer_.record(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

void Engine::advance(const RangeTask& after_forces) {
  bool rebuild_now = dirty_ || (!config_.skip_pairs && list_.offsets().empty());
  if (slabs_) rebuild_now = slabs_->transport().any(rebuild_now);  // a rebuild is collective
  if (rebuild_now) rebuild();
  if (!forces_valid_) {
    for (auto& l : particles_.load) l.clear();
    compute_forces();
    forces_valid_ = true;
  }
  // Velocity Verlet as a leapfrog: the second half-kick of the last step and the first of this one are
  // one kick of dt, fused with the drift into a single pass over the particles (every pass over the
  // arrays costs). Between steps velocities lag half a step behind the positions until synchronize()
  // applies the pending half kick.
  const double dt = config_.time_step;
  const double first = synced_ ? 0.5 * dt : dt;
  // Each range's flags and top speed in its own slot, combined after (in any order: or and max).
  auto drift = [&](int t) {
    const std::size_t lo = even_begin(t), hi = even_begin(t + 1);
    const std::span<const Vec3> built = list_.build_positions();
    auto& p = particles_;
    const auto o = built.size() >= hi
                       ? kick_drift<true>(lo, hi, first, dt, config_.gravity, config_.box, p.x.data(),
                                          p.v.data(), p.w.data(), p.load.data(), p.inv_mass.data(),
                                          p.inv_inertia.data(), dead_.data(), built.data(), list_)
                       : kick_drift<false>(lo, hi, first, dt, config_.gravity, config_.box, p.x.data(),
                                           p.v.data(), p.w.data(), p.load.data(), p.inv_mass.data(),
                                           p.inv_inertia.data(), dead_.data(), built.data(), list_);
    range_out_[static_cast<std::size_t>(t)] = {o.stale, o.broken, o.max_v2, {}};
  };
  run_ranges(threads_, team_, drift);
  int stale = 0, broken = 0;
  double max_v2 = 0;
  for (const RangeOut& o : range_out_) {
    stale |= o.stale;
    broken |= o.broken;
    max_v2 = std::max(max_v2, o.max_v2);
  }
  synced_ = false;
  time_ += dt;
  ++steps_;
  if (broken) throw_non_finite();  // before a rebuild, whose cell search needs finite positions
  rebuild_now = (stale && !config_.skip_pairs) || dirty_;  // without a list nothing goes stale
  if (slabs_) {
    rebuild_now = slabs_->transport().any(rebuild_now);
    if (!rebuild_now) max_v2 = std::max(max_v2, slabs_->refresh(particles_));  // ghosts bound pruning too
  }
  // No sphere has moved more than this since the pruned list was made: the fastest one's path bounds
  // all, plus what rounding of the positions can add (an ulp of a coordinate of up to ~20 m per step).
  max_speed_ = std::sqrt(max_v2);
  drift_since_prune_ += max_speed_ * dt + 4e-15;
  if (rebuild_now) rebuild();
  compute_forces(after_forces);
}

void Engine::run_task(const RangeTask& task) const {
  run_ranges(threads_, team_, [&](int t) { task(t, own_begin(t), own_begin(t + 1)); });
}

void Engine::synchronize() {
  if (synced_ || !forces_valid_) return;
  run_ranges(threads_, team_,
             [&](int t) { kick(even_begin(t), even_begin(t + 1), 0.5 * config_.time_step); });
  synced_ = true;
}

void Engine::compute_forces(const RangeTask& after_forces) {
  std::visit([&](const auto& d) { compute_forces_with(d, after_forces); }, deck_);
}

template <class D>
void Engine::compute_forces_with(const D& deck, const RangeTask& after_forces) {
  // The pruned list holds the pairs closer than R_i + R_j + inner_skin_ when it was made; a pair left out
  // cannot touch before the two spheres have moved inner_skin_ between them, so it serves until some
  // sphere may have moved half of that (less a relative 1e-9, for rounding). The inner skin is chosen at
  // each pruning so that, at the present top speed, the list serves about prune_interval steps: fast
  // spheres get a wider one, a bed at rest a thin one.
  const bool prune = !pruned_valid_ || drift_since_prune_ >= 0.5 * inner_skin_ * (1.0 - 1e-9);
  if (prune)
    inner_skin_ = config_.prune_interval > 0
                      ? std::clamp(2.0 * max_speed_ * config_.time_step * config_.prune_interval,
                                   1e-3 * config_.skin, config_.skin)
                      : 0.0;
  const double inner_skin = inner_skin_;
  const double prune_skin = prune ? inner_skin : -1.0;
  if (deck_hole_.size() < particles_.size()) deck_hole_.resize(particles_.size(), kHoleNotLooked);
  run_ranges(threads_, team_, [&](int t) {
    const std::size_t lo = range_begin(t), hi = range_begin(t + 1);
    range_out_[static_cast<std::size_t>(t)].counts = force_pass(scratch_[t], lo, hi, deck, prune_skin);
    if (after_forces) after_forces(t, own_begin(t), own_begin(t + 1));
  });
  std::int64_t pair_contacts = 0, deck_contacts = 0;
  for (const RangeOut& o : range_out_) {
    pair_contacts += o.counts.pair_contacts;
    deck_contacts += o.counts.deck_contacts;
  }
  for (const ThreadScratch& s : scratch_)
    for (std::size_t k = 0; k < s.pair.ghost_slot.size(); ++k)
      particles_.load[s.pair.ghost_slot[k]] += s.pair.ghost_load[k];
  counts_ = {pair_contacts, deck_contacts};
  const OverlapWatch* deepest = nullptr;
  for (const ThreadScratch& s : scratch_)
    for (const OverlapWatch* w : {&s.pair.deepest, &s.deck.deepest})
      if (w->excess > 0 && (!deepest || w->excess > deepest->excess)) deepest = w;
  if (deepest) throw_overlap(*deepest);
  if (prune) {
    drift_since_prune_ = 0;
    pruned_valid_ = inner_skin > 0;
    ++prunings_;
  }
}

// One thread's share of the force evaluation, for the spheres in slots [lo, hi): its pairs (none without
// a list), then its deck contacts, in the deck's own (moving) frame.
template <class D>
StepCounts Engine::force_pass(ThreadScratch& s, std::size_t lo, std::size_t hi, const D& deck,
                              double prune_skin) {
  StepCounts counts;
  for (OverlapWatch* w : {&s.pair.deepest, &s.deck.deepest}) w->declared_speed = config_.max_impact_speed;
  s.pair.deepest.modulus = config_.pair_law.normal.effective_modulus;
  s.deck.deepest.modulus = config_.deck_law.normal.effective_modulus;
  if (!config_.skip_pairs)
    counts.pair_contacts =
        PairPass{particles_, list_, config_.box, config_.pair_law, config_.time_step, owned_}.run(
            s.pair, lo, hi, prune_skin);
  const DeckPass<D> deck_pass{particles_,        dead_.data(),       deck,
                              deck_shift(),      deck_velocity(),    config_.deck_law,
                              config_.time_step, heaviest_inv_mass_, deck_hole_.data()};
  // Own spheres only: a ghost's deck contacts are its owner's.
  counts.deck_contacts = deck_pass.run(s.deck, std::min(lo, owned_), std::min(hi, owned_));
  return counts;
}

BlowUpFacts Engine::facts_of(std::size_t i) const {
  BlowUpFacts f;
  f.time_s = time_;
  f.step = steps_;
  f.id_i = particles_.id[i];
  f.radius_i = particles_.radius[i];
  f.mass_i = 1.0 / particles_.inv_mass[i];
  return f;
}

void Engine::throw_non_finite() const {
  const auto finite = [](const Vec3& a) {
    return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
  };
  for (std::size_t i = 0; i < owned_; ++i)
    if (!dead_[i] && !(finite(particles_.x[i]) && finite(particles_.v[i]) && finite(particles_.w[i]))) {
      BlowUpFacts f = facts_of(i);
      f.kind = BlowUpFacts::Kind::kNonFinite;
      throw BlowUp(f);
    }
  throw core::RuntimeFailure("the step loop saw a non-finite velocity but no sphere holds one");
}

void Engine::throw_overlap(const OverlapWatch& w) const {
  BlowUpFacts f = facts_of(w.i);
  f.kind = BlowUpFacts::Kind::kOverlap;
  f.overlap = w.overlap;
  f.limit = w.limit;
  f.loading_mass = w.loading_mass;
  f.with_deck = w.deck;
  if (!w.deck) {
    f.id_j = particles_.id[w.j];
    f.radius_j = particles_.radius[w.j];
    f.mass_j = 1.0 / particles_.inv_mass[w.j];
  }
  throw BlowUp(f);
}

void Engine::save(StateWriter& out) {
  rebuild();  // both the saving run and the restored one continue from this exact list
  // The spheres in file order, and their touching pairs by index in it.
  std::vector<NeighborList::TouchingPair> pairs;
  Particles gathered;
  bool decomposed = false;
  if (slabs_) {
    StateWriter mine;
    mine.put<std::uint64_t>(owned_);
    for (std::size_t i = 0; i < owned_; ++i) particles_.for_each_array([&](auto& a) { mine.put(a[i]); });
    list_.touching_pairs(carried_);
    std::vector<IdPair> ids;
    for (const auto& e : carried_) ids.push_back({particles_.id[e.i], particles_.id[e.j], e.xi});
    mine.put_vector(ids);
    const auto blobs = slabs_->gather(mine.bytes());
    if (blobs.empty()) return;  // not part 0
    std::vector<IdPair> by_id;
    for (const auto& b : blobs) {
      StateReader r(b);
      const auto n = r.get<std::uint64_t>();
      for (std::uint64_t k = 0; k < n; ++k)
        gathered.for_each_array(
            [&](auto& a) { a.push_back(r.template get<typename std::decay_t<decltype(a)>::value_type>()); });
      const auto part_pairs = r.get_vector<IdPair>();
      by_id.insert(by_id.end(), part_pairs.begin(), part_pairs.end());
    }
    std::vector<std::pair<std::uint64_t, std::uint32_t>> index;
    for (std::size_t k = 0; k < gathered.size(); ++k)
      index.push_back({gathered.id[k], static_cast<std::uint32_t>(k)});
    std::sort(index.begin(), index.end());
    auto at = [&](std::uint64_t id) {
      return std::lower_bound(index.begin(), index.end(), std::pair{id, std::uint32_t{0}})->second;
    };
    // A pair across an edge is held by both parts, the same way round: once is enough.
    std::sort(by_id.begin(), by_id.end(),
              [](const IdPair& x, const IdPair& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    for (std::size_t k = 0; k < by_id.size(); ++k)
      if (k == 0 || by_id[k].a != by_id[k - 1].a || by_id[k].b != by_id[k - 1].b)
        pairs.push_back({at(by_id[k].a), at(by_id[k].b), by_id[k].xi});
    decomposed = true;
  } else {
    list_.touching_pairs(pairs);  // slots as they are after this rebuild
  }
  out.put(time_);
  out.put(steps_);
  out.put(config_.time_step);
  out.put(config_.gravity);
  out.put(config_.motion);
  out.put(forces_valid_);
  out.put(synced_);
  Particles& all = decomposed ? gathered : particles_;
  all.for_each_array([&](auto& a) { out.put_vector(a); });
  out.put_vector(pairs);
}

void Engine::load(StateReader& in) {
  time_ = in.get<double>();
  steps_ = in.get<std::int64_t>();
  config_.time_step = in.get<double>();
  config_.gravity = in.get<Vec3>();
  config_.motion = in.get<DeckMotion>();
  const bool valid = in.get<bool>();
  const bool synced = in.get<bool>();
  particles_.for_each_array(
      [&](auto& a) { a = in.get_vector<typename std::decay_t<decltype(a)>::value_type>(); });
  const auto pairs = in.get_vector<NeighborList::TouchingPair>();
  if (slabs_) {
    // This part's spheres, in file order (on the layout that saved it: its own, in its own slot order).
    id_pairs_.clear();
    for (const auto& e : pairs) id_pairs_.push_back({particles_.id[e.i], particles_.id[e.j], e.xi});
    std::vector<std::uint8_t> other(particles_.size(), 0);
    for (std::size_t i = 0; i < particles_.size(); ++i)
      other[i] = slabs_->owner_of(particles_.x[i].y) != slabs_->rank() ? 1 : 0;
    particles_.compact(other);
    owned_ = particles_.size();
    dead_.assign(owned_, 0);
    dead_count_ = 0;
    pending_.clear();
    rebuild_decomposed(false);
  } else {
    dead_.assign(particles_.size(), 0);
    dead_count_ = 0;
    owned_ = particles_.size();
    rebuild();  // a state saved by this engine is in cell order already: the sort changes nothing
    list_.restore_pairs(pairs, new_of_old_);
  }
  forces_valid_ = valid;  // the saved loads are those of the saved positions
  synced_ = synced;
}

std::size_t Engine::memory_bytes() const {
  const auto& p = particles_;
  std::size_t b =
      (p.x.capacity() + p.v.capacity() + p.w.capacity()) * sizeof(Vec3) + p.load.capacity() * sizeof(Load) +
      (p.radius.capacity() + p.sqrt_radius.capacity() + p.inv_mass.capacity() + p.inv_inertia.capacity()) *
          sizeof(double) +
      p.id.capacity() * 8 + p.size_class.capacity() * 4 + p.deck_touches.capacity() +
      p.deck_history.capacity() * sizeof(DeckHistory) + dead_.capacity() +
      deck_hole_.capacity() * sizeof(std::int64_t);
  b += list_.memory_bytes() + carried_.capacity() * sizeof(NeighborList::TouchingPair);
  for (const auto& s : scratch_) b += s.pair.memory_bytes() + sizeof(DeckScratch);
  return b;
}

}  // namespace sift::dem
