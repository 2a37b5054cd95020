#include "sift/dem/screen_simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "sift/core/contact_time.hpp"
#include "sift/core/random.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/state_io.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sift::dem {
namespace {
std::string fmt_seconds(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The likely cause of a blow-up, in terms of what the case controls: the time step against the contact
// time of the impacts that happen. An overlap this deep is the peak of an undamped Hertz impact at some
// speed (the inverse of core::hertz_peak_overlap): when that speed is above the one the case declares,
// the time step, chosen for the declared speed, is too long for the contact it has to resolve.
std::string blow_up_cause(const BlowUpFacts& f, const core::Case& c) {
  const double dt = c.run.time_step_s, declared = c.run.max_impact_speed_m_s;
  const double modulus = c.material.effective_modulus();
  const std::string declared_text = "run.max_impact_speed_m_s = " + fmt_seconds(declared) +
                                    " m/s, run.time_step_s = " + fmt_seconds(dt) + " s";
  if (f.kind == BlowUpFacts::Kind::kNonFinite)
    return "Likely cause: the time step against the impact speed: an impact faster than the case declares (" +
           declared_text +
           ") is not resolved by the step. Declare a higher run.max_impact_speed_m_s (the time "
           "step follows it) or set a shorter run.time_step_s.";
  const double rbar = f.with_deck ? f.radius_i : f.radius_i * f.radius_j / (f.radius_i + f.radius_j);
  // The slowest impact that can reach the overlap is that of the heaviest body that can load the contact
  // (the mass its limit was set for: the heavier sphere of a pair, the heaviest of the bed on the deck).
  const double mbar = f.loading_mass > 0 ? f.loading_mass
                      : f.with_deck      ? f.mass_i
                                         : f.mass_i * f.mass_j / (f.mass_i + f.mass_j);
  const double speed = core::hertz_impact_speed(modulus, rbar, mbar, f.overlap);
  const double contact = core::hertz_contact_time(modulus, rbar, mbar, speed);
  std::string out =
      "Likely cause: the time step against the impact speed: an overlap this deep takes an impact of "
      "at least " +
      fmt_seconds(speed) + " m/s (undamped Hertz, by a body of " + fmt_seconds(1e3 * mbar) +
      " g), whose contact time is at most " + fmt_seconds(contact) +
      " s; the case declares " + declared_text + ".";
  if (speed > declared)
    out += " Declare run.max_impact_speed_m_s of at least " + fmt_seconds(speed) +
           " (the time step follows it), or find what throws spheres that fast (feed inlet speed and drop "
           "height, vibration).";
  else if (dt > contact / 10.0)
    out += " The time step is above a tenth of that contact time: set run.time_step_s below " +
           fmt_seconds(contact / 10.0) + " s.";
  return out;
}

EngineConfig engine_config(const core::Case& c, int threads) {
  EngineConfig e;
  e.pair_law = ContactLaw::between(c.material, c.material.surface);
  e.deck_law = ContactLaw::between(c.material, c.deck_surface);
  e.gravity = deck_frame_gravity(c.design.incline_rad);
  e.time_step = c.run.time_step_s;
  e.skin = c.run.skin;
  e.box = {c.design.width, 0.0};
  e.motion = {c.design.amplitude, c.design.frequency_hz, c.design.vibration_angle_rad};
  e.threads = threads;
  e.max_impact_speed = c.run.max_impact_speed_m_s;
  return e;
}

std::int64_t steps_for(double seconds, double dt) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(seconds / dt)));
}

}  // namespace

ScreenSimulation::ScreenSimulation(const core::Case& c, int threads, std::uint64_t seed)
    : case_(c), engine_(engine_config(c, threads), PerforatedDeck(c.design)), deck_(c.design), rng_(seed) {
  const std::size_t n = c.feed.classes.size();
  double norm = 0;
  for (const auto& k : c.feed.classes) {
    class_mass_.push_back(c.material.sphere_mass(k.diameter));
    number_weight_.push_back(k.mass_fraction / class_mass_.back());  // numbers ~ mass fraction / mass
    norm += number_weight_.back();
  }
  for (double& w : number_weight_) w /= norm;
  fed_.assign(n, 0);
  under_.assign(n, 0);
  over_.assign(n, 0);
}

void ScreenSimulation::feed_batch() {
  const auto& f = case_.feed;
  counters_.feed_debt_kg += f.mass_rate_kg_s * kFeedInterval;
  if (counters_.feed_debt_kg <= 0) return;
  const double t = engine_.time();
  const Vec3 shift = engine_.deck_displacement();
  const double width = case_.design.width;
  const double dmax = core::largest_diameter(f);
  // Existing spheres that could overlap the release band.
  const auto& p = engine_.particles();
  const double z0 = shift.z + f.drop_height + 0.5 * dmax;
  struct Placed {
    Vec3 x;
    double r;
  };
  std::vector<Placed> near;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (engine_.alive(i) && p.x[i].z + p.radius[i] > z0 - 0.5 * dmax &&
        p.x[i].y < f.zone_start + f.zone_length + dmax + shift.y)
      near.push_back({p.x[i], p.radius[i]});
  // Portable draws (core/random.hpp): the same seed gives the same feed on every standard library.
  auto u = [this] { return core::uniform01(rng_); };
  double band = dmax;
  while (counters_.feed_debt_kg > 0) {
    const int cls = static_cast<int>(core::pick_weighted(number_weight_, rng_));
    const double r = 0.5 * f.classes[cls].diameter;
    // The zone is on the deck, which is displaced by `shift` now: placed in the engine frame without it,
    // a sphere near the back wall would start inside the wall and be shot off at metres per second.
    const double y_lo = std::max(f.zone_start + r, r) + shift.y,
                 y_hi = std::max(y_lo, f.zone_start + f.zone_length - r + shift.y);
    Vec3 x;
    bool placed = false;
    for (int attempt = 0; !placed; ++attempt) {
      if (attempt > 0 && attempt % 50 == 0) band += dmax;  // crowded: release from a taller band
      x = {u() * width, y_lo + u() * (y_hi - y_lo), z0 + u() * band};
      placed = true;
      for (const auto& q : near) {
        Vec3 d = x - q.x;
        // Both x in [0, width) (engine positions are wrapped): one period at most, without a division
        // and std::round per pair of the O(band x batch) test.
        if (d.x > 0.5 * width)
          d.x -= width;
        else if (d.x < -0.5 * width)
          d.x += width;
        if (norm2(d) < (r + q.r) * (r + q.r)) {
          placed = false;
          break;
        }
      }
    }
    const std::uint64_t id = counters_.next_id++;
    engine_.add({x, {0.0, 0.0, -f.inlet_speed_m_s}, {}, r, case_.material.density_kg_m3, id, cls});
    near.push_back({x, r});
    fed_time_.push_back(t);
    ++fed_[cls];
    feed_buf_.push_back({t, id, cls, x.y - shift.y, class_mass_[cls]});
    counters_.feed_debt_kg -= class_mass_[cls];
  }
}

// After each step: spheres below the plate have passed, spheres beyond the discharge end are oversize,
// all others are observed by the attempt tracker. The per-sphere work runs on the engine's threads over
// contiguous slot ranges (the tracker's states are per id, so they do not meet); the attempts that end
// and the spheres that leave are then taken in thread order, which is slot order for any thread count.
void ScreenSimulation::record_outflow() {
  const auto& p = engine_.particles();
  const Vec3 shift = engine_.deck_displacement();
  const Vec3 vdeck = engine_.deck_velocity();
  const double t = engine_.time();
  tracker_.reserve(counters_.next_id);  // no state is added from the threads
  const int threads = engine_.config().threads;
  thread_buf_.resize(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
#ifdef _OPENMP
    const int tid = omp_get_thread_num();
#else
    const int tid = 0;
#endif
    ThreadBuffers& buf = thread_buf_[static_cast<std::size_t>(tid)];
    buf.attempts.clear();
    buf.leaving.clear();
    const std::size_t lo = engine_.slot_range_begin(tid), hi = engine_.slot_range_begin(tid + 1);
    for (std::size_t i = lo; i < hi; ++i) {
      if (!engine_.alive(i)) continue;
      const Vec3 x = p.x[i] - shift;
      const double r = p.radius[i];
      const PerforatedDeck::Fate fate = deck_.fate(x, r);
      if (fate == PerforatedDeck::Fate::kPassed) {
        buf.leaving.push_back({i, core::OutflowKind::kUndersize, x.y});
      } else if (fate == PerforatedDeck::Fate::kOversize) {
        buf.leaving.push_back({i, core::OutflowKind::kOversize, x.y});
      } else if (tracker_.watches(p.id[i], x.z - r)) {
        const bool near_deck = x.z - r <= tracker_.gap(r);  // within the attempt gap of the top plane
        const std::int64_t hole = near_deck ? deck_.hole_at(x.x, x.y) : -1;
        tracker_.observe(t, p.id[i], p.size_class[i], x, p.v[i] - vdeck, r, hole, buf.attempts);
      }
    }
  }
  leaving_.clear();
  for (const ThreadBuffers& buf : thread_buf_) {
    attempts_buf_.insert(attempts_buf_.end(), buf.attempts.begin(), buf.attempts.end());
    for (const Leaving& l : buf.leaving) {
      const std::uint64_t id = p.id[l.slot];
      const std::int32_t cls = p.size_class[l.slot];
      const bool under = l.kind == core::OutflowKind::kUndersize;
      std::int32_t attempts = 0;
      if (under) {
        attempts = tracker_.passed(t, id, attempts_buf_);
        attempts_buf_.back().size_class = cls;
        ++under_[cls];
      } else {
        attempts = tracker_.left(id, attempts_buf_);
        ++over_[cls];
      }
      outflow_buf_.push_back({t, id, cls, l.y, class_mass_[cls], fed_time_[id], attempts, l.kind});
      leaving_.push_back(l.slot);
    }
  }
  for (std::size_t i : leaving_) engine_.remove(i);
}

void ScreenSimulation::write_snapshot(core::RunFileWriter& out) {
  const auto& p = engine_.particles();
  std::vector<Vec3> x, v;
  std::vector<double> d;
  std::vector<std::int32_t> cls;
  std::vector<std::uint64_t> id;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!engine_.alive(i)) continue;
    x.push_back(p.x[i]);
    v.push_back(p.v[i]);
    d.push_back(2.0 * p.radius[i]);
    cls.push_back(p.size_class[i]);
    id.push_back(p.id[i]);
  }
  out.write_snapshot({engine_.step_count(), engine_.time(), x, v, d, cls, id});
}

void ScreenSimulation::flush_events(core::RunFileWriter& out) {
  out.append(std::span<const core::FeedEvent>(feed_buf_));
  out.append(std::span<const core::AttemptEvent>(attempts_buf_));
  out.append(std::span<const core::OutflowEvent>(outflow_buf_));
  feed_buf_.clear();
  attempts_buf_.clear();
  outflow_buf_.clear();
}

std::vector<core::ClassSummary> ScreenSimulation::summary() const {
  std::vector<core::ClassSummary> s(case_.feed.classes.size());
  const auto& p = engine_.particles();
  std::vector<std::int64_t> on_deck(s.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (engine_.alive(i)) ++on_deck[p.size_class[i]];
  for (std::size_t k = 0; k < s.size(); ++k) {
    // Every sphere of a class has the same mass: count x mass keeps the balance exact.
    const double m = class_mass_[k];
    s[k] = {case_.feed.classes[k].diameter,
            fed_[k],
            under_[k],
            over_[k],
            on_deck[k],
            static_cast<double>(fed_[k]) * m,
            static_cast<double>(under_[k]) * m,
            static_cast<double>(over_[k]) * m,
            static_cast<double>(on_deck[k]) * m};
  }
  return s;
}

void ScreenSimulation::checkpoint(core::RunFileWriter& out) {
  flush_events(out);
  const auto s = summary();
  out.write_summary(s);
  const auto blob = save();
  out.checkpoint(blob, engine_.step_count(), engine_.time());
}

void ScreenSimulation::run_to(double end_time, core::RunFileWriter& out,
                              const std::function<void(const Progress&)>& progress) {
  const double dt = case_.run.time_step_s;
  const std::int64_t end_step = static_cast<std::int64_t>(std::llround(end_time / dt));
  const std::int64_t feed_every = steps_for(kFeedInterval, dt);
  const std::int64_t snap_every = steps_for(case_.run.snapshot_every_s, dt);
  const std::int64_t ckpt_every = steps_for(case_.run.checkpoint_every_s, dt);
  const std::int64_t report_every = steps_for(0.01, dt);
  auto report = [&] {
    if (!progress) return;
    std::int64_t passed = 0, over = 0, fed = 0;
    for (std::size_t k = 0; k < fed_.size(); ++k) {
      passed += under_[k];
      over += over_[k];
      fed += fed_[k];
    }
    progress({engine_.time(), end_time, engine_.live_count(), passed, over, fed});
  };
  while (engine_.step_count() < end_step) {
    const std::int64_t s = engine_.step_count();
    // The checkpoint comes first in a step, so that a run resumed from it repeats the rest of the step.
    if (s > 0 && s % ckpt_every == 0 && s != resumed_step_) checkpoint(out);
    if (s % feed_every == 0) feed_batch();
    if (s % snap_every == 0) write_snapshot(out);
    particle_steps_ += static_cast<std::int64_t>(engine_.live_count());
    try {
      engine_.step();
    } catch (const BlowUp& e) {
      double checkpoint_s = -1;
      std::int64_t checkpoint_step = 0;
      const bool has_checkpoint = !out.last_checkpoint(&checkpoint_step, &checkpoint_s).empty();
      throw core::RuntimeFailure(std::string(e.what()) + ". " + blow_up_cause(e.facts(), case_) +
                                 (has_checkpoint ? " The run file keeps its last checkpoint (t = " +
                                                       fmt_seconds(checkpoint_s) + " s)."
                                                 : " No checkpoint was written before it."));
    }
    record_outflow();
    if (engine_.step_count() % report_every == 0) report();
  }
  if (engine_.step_count() != resumed_step_) checkpoint(out);  // extensible later with --resume --end-time
  write_snapshot(out);
  std::vector<core::AttemptEvent> open;
  tracker_.flush_open(open);
  out.append(std::span<const core::AttemptEvent>(open));
  report();
}

namespace {
// Checkpoint layouts. 2: begins with this tag. 1 (untagged, sift before 2026-12-15): its counters carried
// three clocks that nothing read, and the state ended with the feed positions, never read either; it is
// still read, so that a run checkpointed by an older build resumes.
constexpr std::array<char, 8> kStateTag = {'s', 'i', 'f', 't', 's', 't', '0', '2'};
struct CountersLayout1 {
  double feed_debt_kg;
  double unused_clocks[3];
  std::uint64_t next_id;
};
bool tagged(std::span<const std::byte> state) {
  return state.size() >= kStateTag.size() &&
         std::memcmp(state.data(), kStateTag.data(), kStateTag.size()) == 0;
}
}  // namespace

std::vector<std::byte> ScreenSimulation::save() {
  StateWriter w;
  w.put(kStateTag);
  engine_.save(w);
  std::ostringstream rng;
  rng << rng_;
  w.put_string(rng.str());
  w.put(counters_);
  w.put_vector(fed_);
  w.put_vector(under_);
  w.put_vector(over_);
  w.put_vector(fed_time_);
  w.put_vector(tracker_.state());
  return std::move(w.bytes());
}

void ScreenSimulation::load(std::span<const std::byte> state) {
  const bool layout2 = tagged(state);
  StateReader r(layout2 ? state.subspan(kStateTag.size()) : state);
  engine_.load(r);
  std::istringstream rng(r.get_string());
  rng >> rng_;
  if (layout2) {
    counters_ = r.get<Counters>();
  } else {
    const auto old = r.get<CountersLayout1>();
    counters_ = {old.feed_debt_kg, old.next_id};
  }
  fed_ = r.get_vector<std::int64_t>();
  under_ = r.get_vector<std::int64_t>();
  over_ = r.get_vector<std::int64_t>();
  fed_time_ = r.get_vector<double>();
  if (!layout2) r.get_vector<double>();  // layout 1's feed positions
  tracker_.restore(r.get_vector<AttemptTracker::State>());
  if (!r.done()) throw std::runtime_error("checkpoint: unexpected trailing data");
  resumed_step_ = engine_.step_count();
}

}  // namespace sift::dem
