#include "sift/dem/engine.hpp"

#include <algorithm>

#include "sift/core/errors.hpp"
#include "sift/dem/state_io.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sift::dem {
namespace {
int thread_id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
int thread_count() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}
}  // namespace

Engine::Engine(const EngineConfig& config, Deck deck) : config_(config), deck_(deck) {
#ifdef _OPENMP
  threads_ = std::max(1, config.threads);
  omp_set_dynamic(0);  // the slot ranges assume exactly threads_ threads
#else
  threads_ = 1;
#endif
  config_.threads = threads_;
  scratch_.resize(threads_);
}

void Engine::add(const ParticleInit& p) {
  particles_.add(p);
  // Between steps velocities lag half a step (leapfrog) and the next step kicks by a whole dt: a sphere
  // added then gets its velocity of half a step earlier, v - g dt/2 in free flight (it is added without
  // contacts), so that it moves exactly as one present from the start would.
  if (!synced_) particles_.v.back() -= (0.5 * config_.time_step) * config_.gravity;
  config_.box.wrap_position(particles_.x.back());
  dead_.push_back(0);
  dirty_ = true;
}

void Engine::remove(std::size_t i) {
  if (dead_[i]) return;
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
  if (config_.skip_pairs) {  // no list: only reclaim the dead slots, in place and in order
    particles_.compact(dead_);
    dead_.assign(particles_.size(), 0);
    dead_count_ = 0;
    dirty_ = false;
    return;
  }
  const std::size_t n = particles_.size();
  const std::size_t live = n - dead_count_;
  list_.spatial_order(particles_, dead_, config_.box, config_.skin, order_);
  new_of_old_.assign(n, NeighborList::kRemoved);
  for (std::size_t k = 0; k < live; ++k) new_of_old_[order_[k]] = static_cast<std::uint32_t>(k);
  order_.resize(live);  // dead slots were sorted last: drop them
  particles_.permute(order_);
  dead_.assign(live, 0);
  dead_count_ = 0;
  list_.touching_pairs(carried_);  // the histories to carry, before the list is rebuilt
  list_.build(particles_, config_.box, config_.skin, threads_);
  list_.restore_pairs(carried_, new_of_old_);

  // Ghost slots per thread: the j beyond the thread's range that its pairs reach.
  const auto offsets = list_.offsets();
  const auto nbr = list_.neighbors();
  for (int t = 0; t < threads_; ++t) {
    auto& g = scratch_[t].ghosts;
    g.slot.clear();
    const std::size_t lo = range_begin(t), hi = range_begin(t + 1);
    for (std::size_t i = lo; i < hi; ++i)
      for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k)
        if (nbr[k] >= hi) g.slot.push_back(nbr[k]);
    std::sort(g.slot.begin(), g.slot.end());
    g.slot.erase(std::unique(g.slot.begin(), g.slot.end()), g.slot.end());
    g.load.assign(g.slot.size(), Load{});
  }
  dirty_ = false;
  pruned_valid_ = false;  // entries are numbered anew
}

namespace {
// One sphere's kick by h with its contact load and gravity: velocity, spin, and the capped rolling moment.
// The step's fused pass and synchronize() both use it.
inline void kick_sphere(Vec3& v, Vec3& w, const Load& l, double inv_mass, double inv_inertia, const Vec3& g,
                        double h) {
  v += h * (l.force * inv_mass + g);
  w += (h * inv_inertia) * l.torque;
  apply_rolling_moment(w, l.rolling, inv_inertia, h);
}
}  // namespace

void Engine::kick(std::size_t lo, std::size_t hi, double h) {
  auto& p = particles_;
  for (std::size_t i = lo; i < hi; ++i)
    if (!dead_[i])
      kick_sphere(p.v[i], p.w[i], p.load[i], p.inv_mass[i], p.inv_inertia[i], config_.gravity, h);
}

void Engine::step() {
  if (dirty_ || (!config_.skip_pairs && list_.offsets().empty())) rebuild();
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
  int stale = 0;
  double max_v2 = 0;
  auto drift = [&](int t, int& stale_out, double& max_v2_out) {
    const std::size_t lo = range_begin(t), hi = range_begin(t + 1);
    const Vec3 g = config_.gravity;
    const Periodicity box = config_.box;
    Vec3* __restrict x = particles_.x.data();
    Vec3* __restrict v = particles_.v.data();
    Vec3* __restrict w = particles_.w.data();
    Load* __restrict load = particles_.load.data();
    const double* __restrict inv_mass = particles_.inv_mass.data();
    const double* __restrict inv_inertia = particles_.inv_inertia.data();
    const std::uint8_t* __restrict dead = dead_.data();
    int st = 0;
    double mv = 0;
    // Without branches: a dead sphere has no velocity, spin or load, and is kicked by 0.
#pragma omp simd reduction(| : st) reduction(max : mv)
    for (std::size_t i = lo; i < hi; ++i) {
      const bool live = dead[i] == 0;
      const double h = live ? first : 0.0;
      Load& l = load[i];
      Vec3 vi = v[i], wi = w[i];
      kick_sphere(vi, wi, l, inv_mass[i], inv_inertia[i], g, h);
      v[i] = vi;
      w[i] = wi;
      l.clear();  // consumed: the force pass adds into cleared loads
      Vec3 xi = x[i] + dt * vi;
      box.wrap_position(xi);
      x[i] = xi;
      st |= (live && list_.moved_too_far(i, xi, box)) ? 1 : 0;
      mv = std::max(mv, norm2(vi));
    }
    stale_out |= st;
    max_v2_out = std::max(max_v2_out, mv);
  };
  // One thread runs the pass itself: a parallel region costs microseconds to open, which is the whole
  // step of a small engine (the passage probe runs many, one per thread). The same code either way.
  if (threads_ == 1) {
    drift(0, stale, max_v2);
  } else {
#pragma omp parallel num_threads(threads_) reduction(| : stale) reduction(max : max_v2)
    drift(thread_id(), stale, max_v2);
  }
  synced_ = false;
  time_ += dt;
  ++steps_;
  // No sphere has moved more than this since the pruned list was made: the fastest one's path bounds
  // all, plus what rounding of the positions can add (an ulp of a coordinate of up to ~20 m per step).
  max_speed_ = std::sqrt(max_v2);
  drift_since_prune_ += max_speed_ * dt + 4e-15;
  if ((stale && !config_.skip_pairs) || dirty_) rebuild();  // without a list nothing goes stale
  compute_forces();
}

void Engine::synchronize() {
  if (synced_ || !forces_valid_) return;
  if (threads_ == 1) {
    kick(0, particles_.size(), 0.5 * config_.time_step);
  } else {
#pragma omp parallel num_threads(threads_)
    {
      const int t = thread_id();
      kick(range_begin(t), range_begin(t + 1), 0.5 * config_.time_step);
    }
  }
  synced_ = true;
}

void Engine::compute_forces() {
  std::visit([&](const auto& d) { compute_forces_with(d); }, deck_);
}

template <class D>
void Engine::compute_forces_with(const D& deck) {
  std::int64_t pair_contacts = 0, deck_contacts = 0;
  bool wrong_team = false;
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
  if (threads_ == 1) {  // without a parallel region, as in step()
    StepCounts c;
    force_pass(scratch_[0], 0, particles_.size(), deck, c, prune ? inner_skin : -1.0);
    pair_contacts = c.pair_contacts;
    deck_contacts = c.deck_contacts;
  } else {
#pragma omp parallel num_threads(threads_) reduction(+ : pair_contacts, deck_contacts) reduction(|| : wrong_team)
    {
      const int t = thread_id();
      wrong_team = thread_count() != threads_;
      StepCounts c;
      force_pass(scratch_[t], range_begin(t), range_begin(t + 1), deck, c, prune ? inner_skin : -1.0);
      pair_contacts += c.pair_contacts;
      deck_contacts += c.deck_contacts;
    }
  }
  if (wrong_team) throw core::RuntimeFailure("OpenMP gave a different thread count than requested");
  for (const ThreadScratch& s : scratch_)
    for (std::size_t k = 0; k < s.ghosts.slot.size(); ++k)
      particles_.load[s.ghosts.slot[k]] += s.ghosts.load[k];
  counts_ = {pair_contacts, deck_contacts};
  if (prune) {
    drift_since_prune_ = 0;
    pruned_valid_ = inner_skin > 0;
    ++prunings_;
  }
}

// One thread's share of the force evaluation, for the spheres in slots [lo, hi). The candidate pairs of
// its rows are taken a chunk at a time: first the touching test over the whole chunk in SIMD lanes, then
// the touching ones queue up and are resolved a batch at a time by the SIMD kernel, as are the deck
// contacts. Dead spheres need no test: they are parked far from everything and never touch.
//
// The candidates are the thread's pruned list, or, with prune_skin >= 0, all its entries of the Verlet
// list: those closer than R_i + R_j + prune_skin then make the new pruned list. The touching pairs come
// in the same order either way (ascending entry), so pruning changes no result, not even in the last bit.
template <class D>
void Engine::force_pass(ThreadScratch& s, std::size_t lo, std::size_t hi, const D& deck, StepCounts& counts,
                        double prune_skin) {
  const Vec3* __restrict x = particles_.x.data();
  const double* __restrict radius = particles_.radius.data();
  const std::uint8_t* __restrict dead = dead_.data();
  const std::uint32_t* __restrict offsets = list_.offsets().data();
  const std::uint32_t* __restrict nbr = list_.neighbors().data();
  const std::uint32_t* __restrict owner = list_.owners().data();
  std::uint8_t* __restrict touching = list_.touching().data();
  TangentialHistory* __restrict hist = list_.history().data();
  const Periodicity box = config_.box;
  std::fill(s.ghosts.load.begin(), s.ghosts.load.end(), Load{});  // own slots were cleared by the kick

  const bool full = prune_skin >= 0.0;
  const bool pairs = !config_.skip_pairs;  // without a list there are no candidates (and no offsets)
  const std::uint32_t first_entry = pairs ? offsets[lo] : 0;
  const std::size_t candidates = !pairs ? 0 : full ? offsets[hi] - first_entry : s.pruned.size();
  if (full) s.pruned.clear();
  CandidateChunk& ch = s.chunk;
  PairQueue& q = s.pairs;
  int queued = 0;
  for (std::size_t c0 = 0; c0 < candidates; c0 += CandidateChunk::kSize) {
    const int n = static_cast<int>(std::min<std::size_t>(CandidateChunk::kSize, candidates - c0));
    if (full)
      for (int e = 0; e < n; ++e) ch.k[e] = first_entry + static_cast<std::uint32_t>(c0 + e);
    else
      std::copy_n(s.pruned.data() + c0, n, ch.k);
#pragma omp simd
    for (int e = 0; e < n; ++e) {
      const std::uint32_t k = ch.k[e];
      const std::uint32_t i = owner[k], j = nbr[k];
      const Vec3 d = box.wrap(x[i] - x[j]);
      const double reach = radius[i] + radius[j];
      const double r2 = norm2(d);
      const double near = reach + prune_skin;
      ch.dx[e] = d.x;
      ch.dy[e] = d.y;
      ch.dz[e] = d.z;
      ch.r2[e] = r2;
      ch.reach[e] = reach;
      ch.touches[e] = r2 < reach * reach ? 1 : 0;
      ch.near[e] = r2 < near * near ? 1 : 0;
    }
    if (full && prune_skin > 0.0) {
      const std::size_t kept = s.pruned.size();
      s.pruned.resize(kept + static_cast<std::size_t>(n));
      std::size_t m = kept;
      for (int e = 0; e < n; ++e) {
        s.pruned[m] = ch.k[e];  // written always, kept only for a near pair
        m += ch.near[e];
      }
      s.pruned.resize(m);
    }
    int hits = 0;
    for (int e = 0; e < n; ++e) {
      const std::uint32_t k = ch.k[e];
      const std::uint8_t now = ch.touches[e];
      // One branch, on contacts that end (rare), not on the pairs that touch (frequent, unpredictable).
      if (touching[k] > now) hist[k] = {};  // the contact ended: its history goes with it
      touching[k] = now;
      ch.hit[hits] = e;  // written always, kept only for a touching pair
      hits += now;
    }
    counts.pair_contacts += hits;
    for (int h = 0; h < hits; ++h) {
      const int e = ch.hit[h];
      const std::uint32_t k = ch.k[e];
      q.k[queued] = k;
      q.i[queued] = owner[k];
      q.j[queued] = nbr[k];
      q.dx[queued] = ch.dx[e];
      q.dy[queued] = ch.dy[e];
      q.dz[queued] = ch.dz[e];
      q.r2[queued] = ch.r2[e];
      q.reach[queued] = ch.reach[e];
      if (++queued == PairQueue::kCapacity) {
        flush_pairs(s, queued, hi);
        queued = 0;
      }
    }
  }
  flush_pairs(s, queued, hi);

  // Deck: resolved in the deck's own (moving) frame; every touching feature keeps its own history.
  const Vec3 deck_shift = deck_displacement() + config_.deck_origin;
  const Vec3 deck_vel = deck_velocity();
  DeckTouch touch[kMaxDeckTouches];
  for (std::size_t i = lo; i < hi; ++i) {
    if (dead[i]) continue;
    const double ri = radius[i];
    const int nt = deck.touches(x[i] - deck_shift, ri, touch);
    if (nt == 0 && particles_.deck_touches[i] == 0) continue;  // off the deck: leave its history alone
    DeckHistory& dh = particles_.deck_history[i];
    std::int64_t keys[kMaxDeckTouches];
    int slot_of[kMaxDeckTouches];
    for (int m = 0; m < nt; ++m) keys[m] = touch[m].feature;
    dh.assign(keys, nt, slot_of);
    const Vec3 vi = particles_.v[i], wi = particles_.w[i];
    ContactBatch& b = s.deck_batch;
    for (int m = 0; m < nt; ++m) {
      const int c = b.size++;
      const Vec3& n = touch[m].normal;
      const Vec3 vrel = contact_velocity(vi, wi, ri, deck_vel, Vec3{}, 0.0, n);
      b.nx[c] = n.x;
      b.ny[c] = n.y;
      b.nz[c] = n.z;
      b.overlap[c] = touch[m].overlap;
      b.sqrt_rbar[c] = particles_.sqrt_radius[i];
      b.vx[c] = vrel.x;
      b.vy[c] = vrel.y;
      b.vz[c] = vrel.z;
      TangentialHistory* h = slot_of[m] >= 0 ? &dh.h[slot_of[m]] : nullptr;
      b.set_history(c, h ? h->xi : Vec3{});
      s.decks.i[c] = static_cast<std::uint32_t>(i);
      s.decks.h[c] = h;
      if (b.full()) flush_decks(s);
    }
    particles_.deck_touches[i] = static_cast<std::uint8_t>(nt);
    counts.deck_contacts += nt;
  }
  flush_decks(s);
}

// Resolves the queued pairs and adds their loads: sphere i's own slot, and j's own slot or ghost.
void Engine::flush_pairs(ThreadScratch& s, int count, std::size_t hi) {
  PairQueue& q = s.pairs;
  ContactBatch& b = s.pair_batch;
  if (count == 0) return;
  b.size = count;
  const Vec3* __restrict v = particles_.v.data();
  const Vec3* __restrict w = particles_.w.data();
  const double* __restrict radius = particles_.radius.data();
  TangentialHistory* __restrict hist = list_.history().data();
  Load* __restrict load = particles_.load.data();
  for (int c = 0; c < count; ++c) {  // gather
    const std::uint32_t i = q.i[c], j = q.j[c];
    const Vec3 dv = v[i] - v[j];
    const double ri = radius[i], rj = radius[j];
    const Vec3 ws = ri * w[i] + rj * w[j];
    b.vx[c] = dv.x;
    b.vy[c] = dv.y;
    b.vz[c] = dv.z;
    q.wx[c] = ws.x;
    q.wy[c] = ws.y;
    q.wz[c] = ws.z;
    b.sqrt_rbar[c] = ri * rj;  // made sqrt(R_bar) below
    b.set_history(c, hist[q.k[c]].xi);
  }
#pragma omp simd
  for (int c = 0; c < count; ++c) {  // contact geometry; the relative velocity as contact_velocity has it
    const double dist = std::sqrt(q.r2[c]);
    const Vec3 n = Vec3{q.dx[c], q.dy[c], q.dz[c]} * (1.0 / dist);
    const Vec3 vrel = Vec3{b.vx[c], b.vy[c], b.vz[c]} - cross(Vec3{q.wx[c], q.wy[c], q.wz[c]}, n);
    b.nx[c] = n.x;
    b.ny[c] = n.y;
    b.nz[c] = n.z;
    b.overlap[c] = q.reach[c] - dist;
    b.sqrt_rbar[c] = std::sqrt(b.sqrt_rbar[c] / q.reach[c]);  // R_bar = R_i R_j / (R_i + R_j)
    b.vx[c] = vrel.x;
    b.vy[c] = vrel.y;
    b.vz[c] = vrel.z;
  }
  const ContactLaw& law = config_.pair_law;
  b.resolve(law, config_.time_step);
  Ghosts& gh = s.ghosts;
  for (int c = 0; c < count; ++c) {  // scatter
    const std::uint32_t i = q.i[c], j = q.j[c];
    hist[q.k[c]].xi = b.history(c);
    const Vec3 f = b.force(c), td = b.torque_dir(c);
    const double ri = radius[i], rj = radius[j];
    Load& li = load[i];
    li.force += f;
    li.torque += ri * td;
    li.rolling += rolling_moment(law.rolling, ri, b.fn[c]);
    Load lj;
    lj.force = -f;
    lj.torque = rj * td;
    lj.rolling = rolling_moment(law.rolling, rj, b.fn[c]);
    if (j < hi) {
      load[j] += lj;
    } else {
      const auto it = std::lower_bound(gh.slot.begin(), gh.slot.end(), j);
      gh.load[static_cast<std::size_t>(it - gh.slot.begin())] += lj;
    }
  }
  b.size = 0;
}

// Resolves the queued deck contacts, keeps their histories and adds the loads on the spheres.
void Engine::flush_decks(ThreadScratch& s) {
  ContactBatch& b = s.deck_batch;
  if (b.size == 0) return;
  const ContactLaw& law = config_.deck_law;
  b.resolve(law, config_.time_step);
  for (int c = 0; c < b.size; ++c) {
    if (s.decks.h[c]) s.decks.h[c]->xi = b.history(c);
    const std::uint32_t i = s.decks.i[c];
    const double ri = particles_.radius[i];
    Load& l = particles_.load[i];
    l.force += b.force(c);
    l.torque += ri * b.torque_dir(c);
    l.rolling += rolling_moment(law.rolling, ri, b.fn[c]);
  }
  b.size = 0;
}

void Engine::save(StateWriter& out) {
  rebuild();  // both the saving run and the restored one continue from this exact list
  out.put(time_);
  out.put(steps_);
  out.put(config_.time_step);
  out.put(config_.gravity);
  out.put(config_.motion);
  out.put(forces_valid_);
  out.put(synced_);
  particles_.for_each_array([&](auto& a) { out.put_vector(a); });
  list_.touching_pairs(carried_);  // slots as they are after this rebuild
  out.put_vector(carried_);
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
  dead_.assign(particles_.size(), 0);
  dead_count_ = 0;
  rebuild();  // the saved slots are already in cell order: this reproduces the saved list exactly
  const auto pairs = in.get_vector<NeighborList::TouchingPair>();
  std::vector<std::uint32_t> same_slot(particles_.size());
  for (std::size_t k = 0; k < same_slot.size(); ++k) same_slot[k] = static_cast<std::uint32_t>(k);
  list_.restore_pairs(pairs, same_slot);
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
      p.deck_history.capacity() * sizeof(DeckHistory) + dead_.capacity();
  b += list_.memory_bytes() + carried_.capacity() * sizeof(NeighborList::TouchingPair);
  for (const auto& s : scratch_)
    b += sizeof(ThreadScratch) + (s.ghosts.slot.capacity() + s.pruned.capacity()) * 4 +
         s.ghosts.load.capacity() * sizeof(Load);
  return b;
}

}  // namespace sift::dem
