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

Engine::Engine(const EngineConfig& config, Deck deck) : config_(config), deck_(std::move(deck)) {
#ifdef _OPENMP
  threads_ = std::max(1, config.threads);
  omp_set_dynamic(0);  // the slot ranges assume exactly threads_ threads
#else
  threads_ = 1;
#endif
  config_.threads = threads_;
  ghosts_.resize(threads_);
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
  list_.build(particles_, config_.box, config_.skin);
  list_.restore_pairs(carried_, new_of_old_);

  // Ghost slots per thread: the j beyond the thread's range that its pairs reach.
  const auto offsets = list_.offsets();
  const auto nbr = list_.neighbors();
  for (int t = 0; t < threads_; ++t) {
    auto& g = ghosts_[t];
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
}

void Engine::kick(std::size_t lo, std::size_t hi, double h) {
  auto& p = particles_;
  const Vec3 g = config_.gravity;
  for (std::size_t i = lo; i < hi; ++i) {
    if (dead_[i]) continue;
    const Load& l = p.load[i];
    p.v[i] += h * (l.force * p.inv_mass[i] + g);
    p.w[i] += (h * p.inv_inertia[i]) * l.torque;
    apply_rolling_moment(p.w[i], l.rolling, p.inv_inertia[i], h);
  }
}

void Engine::step() {
  if (dirty_ || list_.offsets().empty()) rebuild();
  if (!forces_valid_) {
    for (auto& l : particles_.load) l.clear();
    compute_forces();
    forces_valid_ = true;
  }
  // Velocity Verlet as a leapfrog: the second half-kick of the last step and the first of this one are
  // one kick of dt, fused with the drift into a single pass over the particles (the step loop is memory
  // bound, and every pass over the arrays costs). Between steps velocities lag half a step behind the
  // positions until synchronize() applies the pending half kick.
  const double dt = config_.time_step;
  const double first = synced_ ? 0.5 * dt : dt;
  int stale = 0;
#pragma omp parallel num_threads(threads_) reduction(| : stale)
  {
    const int t = thread_id();
    const std::size_t lo = range_begin(t), hi = range_begin(t + 1);
    auto& p = particles_;
    const Vec3 g = config_.gravity;
    for (std::size_t i = lo; i < hi; ++i) {
      if (dead_[i]) continue;
      Load& l = p.load[i];
      p.v[i] += first * (l.force * p.inv_mass[i] + g);
      p.w[i] += (first * p.inv_inertia[i]) * l.torque;
      apply_rolling_moment(p.w[i], l.rolling, p.inv_inertia[i], first);
      l.clear();  // consumed: the force pass adds into cleared loads
      p.x[i] += dt * p.v[i];
      config_.box.wrap_position(p.x[i]);
      stale |= list_.moved_too_far(i, p.x[i], config_.box) ? 1 : 0;
    }
  }
  synced_ = false;
  time_ += dt;
  ++steps_;
  if (stale || dirty_) rebuild();
  compute_forces();
}

void Engine::synchronize() {
  if (synced_ || !forces_valid_) return;
#pragma omp parallel num_threads(threads_)
  {
    const int t = thread_id();
    kick(range_begin(t), range_begin(t + 1), 0.5 * config_.time_step);
  }
  synced_ = true;
}

void Engine::compute_forces() {
  std::visit([&](const auto& d) { compute_forces_with(d); }, deck_);
}

template <class D>
void Engine::compute_forces_with(const D& deck) {
  auto& p = particles_;
  const auto offsets = list_.offsets();
  const auto nbr = list_.neighbors();
  const auto sqrt_rbar = list_.sqrt_reduced_radius();
  const auto hist = list_.history();
  const auto touching = list_.touching();
  const ContactLaw pair_law = config_.pair_law, deck_law = config_.deck_law;
  const Periodicity box = config_.box;
  const double dt = config_.time_step;
  const Vec3 deck_shift = deck_displacement() + config_.deck_origin;
  const Vec3 deck_vel = deck_velocity();
  std::int64_t pair_contacts = 0, deck_contacts = 0;
  bool wrong_team = false;

#pragma omp parallel num_threads(threads_) reduction(+ : pair_contacts, deck_contacts) reduction(|| : wrong_team)
  {
    const int t = thread_id();
    wrong_team = thread_count() != threads_;
    const std::size_t lo = range_begin(t), hi = range_begin(t + 1);
    Ghosts& gh = ghosts_[t];
    std::fill(gh.load.begin(), gh.load.end(), Load{});  // loads of own slots were cleared by the kick

    DeckTouch touch[kMaxDeckTouches];
    for (std::size_t i = lo; i < hi; ++i) {
      if (dead_[i]) continue;
      const Vec3 xi = p.x[i], vi = p.v[i], wi = p.w[i];
      const double ri = p.radius[i];
      Load li;
      for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
        const std::uint32_t j = nbr[k];
        const Vec3 d = box.wrap(xi - p.x[j]);
        const double rj = p.radius[j];
        const double reach = ri + rj;
        const double r2 = norm2(d);
        if (r2 >= reach * reach) {
          if (touching[k]) {
            touching[k] = 0;
            hist[k] = {};
          }
          continue;
        }
        const double dist = std::sqrt(r2);
        const Vec3 n = d * (1.0 / dist);
        const Vec3 vrel = contact_velocity(vi, wi, ri, p.v[j], p.w[j], rj, n);
        const ContactResult c = resolve_contact(pair_law, hist[k], n, reach - dist, sqrt_rbar[k], vrel, dt);
        touching[k] = 1;
        ++pair_contacts;
        li.force += c.force;
        li.torque += ri * c.torque_dir;
        li.rolling += rolling_moment(pair_law.rolling, ri, c.normal_force);
        Load lj;
        lj.force = -c.force;
        lj.torque = rj * c.torque_dir;
        lj.rolling = rolling_moment(pair_law.rolling, rj, c.normal_force);
        if (j < hi) {
          p.load[j] += lj;
        } else {
          const auto it = std::lower_bound(gh.slot.begin(), gh.slot.end(), j);
          gh.load[static_cast<std::size_t>(it - gh.slot.begin())] += lj;
        }
      }

      // Deck: resolved in the deck's own (moving) frame; every touching feature keeps its own history.
      const int nt = deck.touches(xi - deck_shift, ri, touch);
      if (nt > 0 || p.deck_touches[i] > 0) {  // most spheres are off the deck: leave their history alone
        DeckHistory& dh = p.deck_history[i];
        std::int64_t keys[kMaxDeckTouches];
        int slot_of[kMaxDeckTouches];
        for (int q = 0; q < nt; ++q) keys[q] = touch[q].feature;
        dh.assign(keys, nt, slot_of);
        for (int q = 0; q < nt; ++q) {
          TangentialHistory spare;
          TangentialHistory* h = slot_of[q] >= 0 ? &dh.h[slot_of[q]] : &spare;
          const Vec3 vrel = contact_velocity(vi, wi, ri, deck_vel, Vec3{}, 0.0, touch[q].normal);
          const ContactResult c =
              resolve_contact(deck_law, *h, touch[q].normal, touch[q].overlap, p.sqrt_radius[i], vrel, dt);
          li.force += c.force;
          li.torque += ri * c.torque_dir;
          li.rolling += rolling_moment(deck_law.rolling, ri, c.normal_force);
        }
        p.deck_touches[i] = static_cast<std::uint8_t>(nt);
        deck_contacts += nt;
      }
      p.load[i] += li;
    }
  }
  if (wrong_team) throw core::RuntimeFailure("OpenMP gave a different thread count than requested");
  for (const Ghosts& g : ghosts_)
    for (std::size_t k = 0; k < g.slot.size(); ++k) p.load[g.slot[k]] += g.load[k];
  counts_ = {pair_contacts, deck_contacts};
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
  for (const auto& g : ghosts_) b += g.slot.capacity() * 4 + g.load.capacity() * sizeof(Load);
  return b;
}

}  // namespace sift::dem
