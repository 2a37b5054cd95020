#include "sift/dem/screen_simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "sift/core/contact_time.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/random.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/state_io.hpp"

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
      " g), whose contact time is at most " + fmt_seconds(contact) + " s; the case declares " +
      declared_text + ".";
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

// The slab edges follow the bed's work at this interval (s): the bed changes over tenths of a second.
constexpr double kBalanceInterval = 0.05;
constexpr double kBalanceBin = 1e-3;  // m, the resolution of the work profile along the deck

// Every part's vector, concatenated in part order (on part 0; empty on the others).
template <class T>
std::vector<T> concatenated(const std::vector<std::vector<std::byte>>& blobs) {
  std::vector<T> all;
  for (const auto& b : blobs) {
    StateReader r(b);
    const auto v = r.get_vector<T>();
    all.insert(all.end(), v.begin(), v.end());
  }
  return all;
}

}  // namespace

ScreenSimulation::~ScreenSimulation() = default;

ScreenSimulation::ScreenSimulation(const core::Case& c, int threads, std::uint64_t seed, Transport* transport)
    : case_(c), engine_(engine_config(c, threads), PerforatedDeck(c.design)), deck_(c.design), rng_(seed) {
  const double dmax = core::largest_diameter(c.feed);
  halo_ = dmax + c.run.skin;  // 2 R_max + skin
  // The feed zone with a sphere beyond it and the deck's travel: part 0 holds every sphere a new one
  // could touch as its own or as a ghost.
  feed_end_y_ = c.feed.zone_start + c.feed.zone_length + dmax + c.design.amplitude;
  if (transport && transport->size() > 1) {
    slabs_ = std::make_unique<SlabDecomposition>(*transport, even_bounds(transport->size()), 0.0);
    engine_.set_decomposition(slabs_.get());
  }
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
  // Part 0 gathers every event before writing it, so it alone keeps the stop rule's window.
  if (c.run.stop.on() && root()) stop_window_ = std::make_unique<StopWindow>(c);
}

// Equal lengths of the deck, with the first edge past the feed zone and every slab between two edges at
// least two halos wide (slab_decomposition.hpp). The end slabs reach beyond the deck.
std::vector<double> ScreenSimulation::even_bounds(int n) const {
  const double length = case_.design.length, gap = 2.0 * halo_ * (1.0 + 1e-9);
  std::vector<double> b(static_cast<std::size_t>(n) + 1);
  for (int r = 1; r < n; ++r) {
    b[r] = std::max(length * r / n, r == 1 ? feed_end_y_ + halo_ : b[r - 1] + gap);
  }
  const int most = 2 + static_cast<int>(std::floor((length - feed_end_y_ - halo_) / gap));
  if (n > 1 && b[n - 1] > length)
    throw core::InputError(
        "ranks", std::to_string(n),
        "at most " + std::to_string(std::max(1, most)) + " for this deck: slab 0 holds the feed zone (to " +
            fmt_seconds(1e3 * (feed_end_y_ + halo_)) + " mm) and every inner slab is at least two halos (" +
            fmt_seconds(2e3 * halo_) + " mm) long on a " + fmt_seconds(1e3 * length) +
            " mm deck; use fewer ranks");
  b.front() = b[1] - 1.0;  // the end slabs reach to -inf and +inf: placeholders
  b.back() = b[n - 1] + 1.0;
  return b;
}

// A sphere that changed part at a rebuild takes its attempt state with it (collective, after every
// rebuild of a decomposed engine: they happen on all parts together).
void ScreenSimulation::hand_over_attempts() {
  if (!slabs_ || engine_.neighbor_builds() == handed_builds_) return;
  handed_builds_ = engine_.neighbor_builds();
  std::vector<std::byte> in;
  for (int dir = 0; dir < 2; ++dir) {  // upwards first, as the migration
    const int to = slabs_->neighbor(dir == 0 ? +1 : -1), from = slabs_->neighbor(dir == 0 ? -1 : +1);
    const auto& ids = slabs_->emigrants(dir == 0 ? 1 : 0);
    StateWriter w;
    w.put<std::uint64_t>(ids.size());
    for (std::uint64_t id : ids) {
      w.put(id);
      w.put(tracker_.state_of(id));
      tracker_.adopt(id, {});  // no stale copy here: flush_open and checkpoints read every state
    }
    slabs_->transport().exchange(to, w.bytes(), from, in);
    if (from < 0) continue;
    StateReader r(in);
    const auto n = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < n; ++k) {
      const auto id = r.get<std::uint64_t>();
      tracker_.adopt(id, r.get<AttemptTracker::State>());
    }
  }
}

// Moves the slab edges towards equal shares of the force pass's work (Engine::work: list entries and
// deck touches, a function of the state, so that a run stays deterministic for its layout; wall-clock
// time would not be). Collective. Each edge goes half way to its target per call, stays strictly
// between the edges on either side of it (a sphere then changes part to a neighbour at most), past the
// feed zone for edge 1, and two halos from the next; a profile that cannot meet that keeps the edges.
void ScreenSimulation::balance() {
  if (!slabs_) return;
  const int n = slabs_->parts();
  const double length = case_.design.length + 0.1;  // the discharge end and beyond
  const std::size_t bins = static_cast<std::size_t>(std::ceil(length / kBalanceBin)) + 1;
  std::vector<double> work(bins, 0.0);
  const auto& p = engine_.particles();
  const double shift = engine_.deck_displacement().y;
  for (std::size_t i = 0; i < engine_.owned_count(); ++i) {
    if (!engine_.alive(i)) continue;
    const double y = std::clamp(p.x[i].y - shift, 0.0, length);
    work[static_cast<std::size_t>(y / kBalanceBin)] += static_cast<double>(engine_.work(i));
  }
  StateWriter w;
  w.put_vector(work);
  const auto blobs = slabs_->gather(w.bytes());
  std::vector<double> b = slabs_->bounds();
  if (root()) {
    std::vector<double> total(bins, 0.0);
    for (const auto& blob : blobs) {
      StateReader r(blob);
      const auto v = r.get_vector<double>();
      for (std::size_t k = 0; k < bins && k < v.size(); ++k) total[k] += v[k];
    }
    double sum = 0;
    for (double x : total) sum += x;
    if (sum > 0) {
      const std::vector<double> old = b;
      const double gap = 2.0 * halo_ * (1.0 + 1e-9);
      double acc = 0;
      std::size_t k = 0;
      for (int r = 1; r < n; ++r) {
        while (k < bins && acc + total[k] < sum * r / n) acc += total[k++];
        const double target = shift + (static_cast<double>(k) + 0.5) * kBalanceBin;
        double e = old[r] + 0.5 * (target - old[r]);
        const double lo = r == 1 ? feed_end_y_ + halo_ : std::max(old[r - 1] + halo_, b[r - 1] + gap);
        const double hi = r == n - 1 ? std::numeric_limits<double>::infinity() : old[r + 1] - halo_;
        e = std::clamp(e, lo, std::max(lo, hi));
        b[r] = e;
      }
      bool ok = true;
      for (int r = 1; r < n; ++r) {
        if (r >= 2 && !(b[r] - b[r - 1] >= gap && b[r] > old[r - 1])) ok = false;
        if (r <= n - 2 && !(b[r] < old[r + 1])) ok = false;
      }
      if (!ok) b = old;
      b.front() = b[1] - 1.0;
      b.back() = b[n - 1] + 1.0;
    }
  }
  StateWriter bw;
  bw.put_vector(b);
  std::vector<std::byte> bytes = bw.bytes();
  slabs_->broadcast(bytes);
  StateReader r(bytes);
  slabs_->set_bounds(r.get_vector<double>());
}

double ScreenSimulation::load_imbalance() {
  if (!slabs_) return 1.0;
  double mine = 0;
  for (std::size_t i = 0; i < engine_.owned_count(); ++i)
    if (engine_.alive(i)) mine += static_cast<double>(engine_.work(i));
  const double most = slabs_->transport().max(mine);
  const double total = static_cast<double>(slabs_->transport().sum(static_cast<std::int64_t>(mine)));
  return total > 0 ? most * slabs_->parts() / total : 1.0;
}

std::int64_t ScreenSimulation::particle_steps() {
  return slabs_ ? slabs_->transport().sum(particle_steps_) : particle_steps_;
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
// all others are observed by the attempt tracker. The per-sphere work (observe_range) runs on the
// engine's slot ranges inside the step's force pass (Engine::step's RangeTask; the tracker's states are
// per id, so the ranges do not meet); the attempts that end and the spheres that leave are then taken
// in range order (take_outflow), which is slot order for any thread count.
void ScreenSimulation::prepare_outflow() {
  tracker_.reserve(counters_.next_id);  // no state is added from the threads
  thread_buf_.resize(static_cast<std::size_t>(engine_.config().threads));
}

void ScreenSimulation::observe_range(int range, std::size_t lo, std::size_t hi) {
  const auto& p = engine_.particles();
  const Vec3 shift = engine_.deck_shift();  // the deck pass's frame, so that its hole lookups serve here
  const Vec3 vdeck = engine_.deck_velocity();
  const double t = engine_.time();
  // How far a sphere's lowest point can have risen above the deck in the last step: its own speed and
  // the deck's, doubled (and 1e-12 m added) for rounding. A sphere in an attempt was within the gap at
  // the last look (or the attempt would have ended), so it is within the gap plus this now: the spheres
  // passed over below are none that the tracker watches, passed or oversize.
  const DeckMotion& motion = engine_.config().motion;
  const double rise =
      2.0 * (engine_.max_speed() + motion.amplitude * motion.omega()) * engine_.config().time_step + 1e-12;
  ThreadBuffers& buf = thread_buf_[static_cast<std::size_t>(range)];
  buf.attempts.clear();
  buf.leaving.clear();
  // Most of a bed is above every attempt's gap and on the deck: nothing below can change for it. They
  // are passed over first in a loop of their own, on local copies of what it reads (the loop below
  // writes through pointers the compiler would have to assume alias them).
  const Vec3* __restrict px = p.x.data();
  const double* __restrict radius = p.radius.data();
  const double floor_z = shift.z + rise, end_y = shift.y + deck_.length();  // end_y: fate()'s oversize
  // Without branches (which sphere is near is a coin toss in a thin bed): every slot is written and the
  // end advanced by 0 or 1.
  buf.near.resize(hi - lo + 1);
  std::uint32_t* __restrict out = buf.near.data();
  std::size_t k = 0;
  for (std::size_t i = lo; i < hi; ++i) {
    out[k] = static_cast<std::uint32_t>(i);
    k += static_cast<std::size_t>((px[i].z - radius[i] <= floor_z + tracker_.gap(radius[i])) |
                                  (px[i].y > end_y));
  }
  buf.near.resize(k);
  for (const std::uint32_t i : buf.near) {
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
      // The deck pass has looked up the hole of most of them already (the same lookup at the same
      // position: the same index); the others are looked up here.
      std::int64_t hole = -1;
      if (near_deck) {
        hole = deck_.within_reach(x, r) ? engine_.deck_hole(i) : kHoleNotLooked;
        if (hole == kHoleNotLooked) hole = deck_.hole_at(x.x, x.y);
      }
      tracker_.observe(t, p.id[i], p.size_class[i], x, p.v[i] - vdeck, r, hole, buf.attempts);
    }
  }
}

void ScreenSimulation::take_outflow() {
  const auto& p = engine_.particles();
  const double t = engine_.time();
  leaving_.clear();
  // Every range's ended attempts first, then every range's passes and discharges: the rows come in the
  // same order for any cut of the ranges (taken range by range, a pass would come before the next
  // range's attempts, and the tables' order, so sums over their rows, would depend on the thread count).
  for (const ThreadBuffers& buf : thread_buf_)
    attempts_buf_.insert(attempts_buf_.end(), buf.attempts.begin(), buf.attempts.end());
  for (const ThreadBuffers& buf : thread_buf_) {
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
      // Only part 0 fed it: the other parts' outflow gets its feed time where the events are gathered.
      const double fed_t = id < fed_time_.size() ? fed_time_[id] : std::numeric_limits<double>::quiet_NaN();
      outflow_buf_.push_back({t, id, cls, l.y, class_mass_[cls], fed_t, attempts, l.kind});
      leaving_.push_back(l.slot);
    }
  }
  for (std::size_t i : leaving_) engine_.remove(i);
}

void ScreenSimulation::write_snapshot(core::RunFileWriter* out) {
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
  if (slabs_) {  // every part's spheres, in part order
    StateWriter w;
    w.put_vector(x);
    w.put_vector(v);
    w.put_vector(d);
    w.put_vector(cls);
    w.put_vector(id);
    const auto blobs = slabs_->gather(w.bytes());
    if (!root()) return;
    x.clear(), v.clear(), d.clear(), cls.clear(), id.clear();
    for (const auto& b : blobs) {
      StateReader r(b);
      auto append = [&r](auto& all) {
        const auto part = r.get_vector<typename std::decay_t<decltype(all)>::value_type>();
        all.insert(all.end(), part.begin(), part.end());
      };
      append(x);
      append(v);
      append(d);
      append(cls);
      append(id);
    }
  }
  out->write_snapshot({engine_.step_count(), engine_.time(), x, v, d, cls, id});
}

void ScreenSimulation::flush_events(core::RunFileWriter* out) {
  if (slabs_) {
    // Part 0 writes every part's events, ordered by time (a stable sort of the parts' lists in part
    // order: the same file for the same layout), the feed times of other parts' outflow filled in.
    StateWriter w;
    w.put_vector(attempts_buf_);
    w.put_vector(outflow_buf_);
    const auto blobs = slabs_->gather(w.bytes());
    attempts_buf_.clear();
    outflow_buf_.clear();
    if (!root()) return;
    for (const auto& b : blobs) {
      StateReader r(b);
      const auto a = r.get_vector<core::AttemptEvent>();
      const auto o = r.get_vector<core::OutflowEvent>();
      attempts_buf_.insert(attempts_buf_.end(), a.begin(), a.end());
      outflow_buf_.insert(outflow_buf_.end(), o.begin(), o.end());
    }
    for (auto& e : outflow_buf_)
      if (e.particle < fed_time_.size()) e.fed_time_s = fed_time_[e.particle];
    auto by_time = [](const auto& a, const auto& b) { return a.time_s < b.time_s; };
    std::stable_sort(attempts_buf_.begin(), attempts_buf_.end(), by_time);
    std::stable_sort(outflow_buf_.begin(), outflow_buf_.end(), by_time);
  }
  // The rule sees what the file holds: the events as written (feed times filled in, in file order).
  if (stop_window_) stop_window_->add(feed_buf_, outflow_buf_);
  out->append(std::span<const core::FeedEvent>(feed_buf_));
  out->append(std::span<const core::AttemptEvent>(attempts_buf_));
  out->append(std::span<const core::OutflowEvent>(outflow_buf_));
  feed_buf_.clear();
  attempts_buf_.clear();
  outflow_buf_.clear();
}

std::vector<core::ClassSummary> ScreenSimulation::summary() {
  std::vector<core::ClassSummary> s(case_.feed.classes.size());
  const auto& p = engine_.particles();
  std::vector<std::int64_t> on_deck(s.size(), 0), under = under_, over = over_;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (engine_.alive(i)) ++on_deck[p.size_class[i]];
  if (slabs_) {  // part 0 fed every sphere; each part counts what left from its slab and what it holds
    StateWriter w;
    w.put_vector(on_deck);
    w.put_vector(under);
    w.put_vector(over);
    const auto blobs = slabs_->gather(w.bytes());
    for (const auto& b : blobs) {
      if (&b == &blobs.front()) continue;  // part 0's own counts are there already
      StateReader r(b);
      for (auto* total : {&on_deck, &under, &over}) {
        const auto v = r.get_vector<std::int64_t>();
        for (std::size_t k = 0; k < total->size() && k < v.size(); ++k) (*total)[k] += v[k];
      }
    }
  }
  for (std::size_t k = 0; k < s.size(); ++k) {
    // Every sphere of a class has the same mass: count x mass keeps the balance exact.
    const double m = class_mass_[k];
    s[k] = {case_.feed.classes[k].diameter,
            fed_[k],
            under[k],
            over[k],
            on_deck[k],
            static_cast<double>(fed_[k]) * m,
            static_cast<double>(under[k]) * m,
            static_cast<double>(over[k]) * m,
            static_cast<double>(on_deck[k]) * m};
  }
  return s;
}

bool ScreenSimulation::checkpoint(core::RunFileWriter* out, bool may_stop) {
  flush_events(out);
  const auto s = summary();
  const auto blob = save();
  bool stop = false;
  if (may_stop && case_.run.stop.on()) {
    // Part 0 holds every event: its answer is every part's, so that all stop at the same step.
    if (stop_window_) {
      stop_verdict_ = stop_window_->check(engine_.time());
      stop = stop_verdict_.stop;
    }
    if (slabs_) stop = slabs_->transport().any(stop);
  }
  if (!root()) return stop;
  out->write_summary(s);
  // Marked before the publish, so that the published file has the mark exactly when it ends the run.
  if (stop) out->mark_stopped(engine_.time());
  out->checkpoint(blob, engine_.step_count(), engine_.time());
  return stop;
}

void ScreenSimulation::run_to(double end_time, core::RunFileWriter* out,
                              const std::function<void(const Progress&)>& progress) {
  const double dt = case_.run.time_step_s;
  // A run its stop rule ended is finished: whatever end time it is resumed to, it ends where it stopped.
  bool ended_by_rule = root() && out && out->stopped_by_rule();
  if (slabs_) ended_by_rule = slabs_->transport().any(ended_by_rule);
  const std::int64_t end_step =
      ended_by_rule ? engine_.step_count() : static_cast<std::int64_t>(std::llround(end_time / dt));
  // A resumed run's window before its checkpoint is in the file: read once, not kept in the checkpoint.
  if (stop_window_ && out && resumed_step_ >= 0 && !stop_window_resumed_ && !ended_by_rule) {
    stop_window_->add(out->feed_rows(), out->outflow_rows());
    stop_window_resumed_ = true;
  }
  const std::int64_t feed_every = steps_for(kFeedInterval, dt);
  const std::int64_t snap_every = steps_for(case_.run.snapshot_every_s, dt);
  const std::int64_t ckpt_every = steps_for(case_.run.checkpoint_every_s, dt);
  const std::int64_t report_every = steps_for(0.01, dt);
  const std::int64_t balance_every = steps_for(kBalanceInterval, dt);
  auto report = [&] {
    std::int64_t passed = 0, over = 0, fed = 0;
    for (std::size_t k = 0; k < fed_.size(); ++k) {
      passed += under_[k];
      over += over_[k];
      fed += fed_[k];
    }
    std::int64_t on_deck = static_cast<std::int64_t>(engine_.live_count());
    if (slabs_) {  // collective on every part, whoever prints
      Transport& t = slabs_->transport();
      passed = t.sum(passed);
      over = t.sum(over);
      on_deck = t.sum(on_deck);
    }
    if (progress && root())
      progress({engine_.time(), end_time, static_cast<std::size_t>(on_deck), passed, over, fed});
  };
  const RangeTask observe = [this](int range, std::size_t lo, std::size_t hi) {
    observe_range(range, lo, hi);
  };
  stopped_by_rule_ = false;
  while (engine_.step_count() < end_step) {
    const std::int64_t s = engine_.step_count();
    // The checkpoint comes first in a step, so that a run resumed from it repeats the rest of the step.
    // A stop there ends the run as an end time at that step would: the closing writes below follow.
    if (s > 0 && s % ckpt_every == 0 && s != resumed_step_ && checkpoint(out, true)) {
      stopped_by_rule_ = true;
      break;
    }
    if (slabs_ && s % balance_every == 0) balance();
    if (s % feed_every == 0 && root()) feed_batch();
    if (s % snap_every == 0) write_snapshot(out);
    particle_steps_ += static_cast<std::int64_t>(engine_.live_count());
    prepare_outflow();
    try {
      // A decomposed run looks after the step instead: the tracker states of the spheres that changed
      // part in the step's rebuild must be handed over first.
      if (slabs_)
        engine_.step();
      else
        engine_.step(observe);
    } catch (const BlowUp& e) {
      double checkpoint_s = -1;
      std::int64_t checkpoint_step = 0;
      const bool has_checkpoint = out && !out->last_checkpoint(&checkpoint_step, &checkpoint_s).empty();
      throw core::RuntimeFailure(std::string(e.what()) + ". " + blow_up_cause(e.facts(), case_) +
                                 (has_checkpoint ? " The run file keeps its last checkpoint (t = " +
                                                       fmt_seconds(checkpoint_s) + " s)."
                                  : out ? " No checkpoint was written before it."
                                        : " The run file keeps its last checkpoint."));
    }
    if (slabs_) {
      hand_over_attempts();
      engine_.run_task(observe);
    }
    take_outflow();
    if (engine_.step_count() % report_every == 0) report();
  }
  // Extensible later with --resume --end-time. At the end time the rule has nothing left to save: not
  // checked, so a run that went the distance is never marked stopped.
  if (!stopped_by_rule_ && engine_.step_count() != resumed_step_) checkpoint(out, false);
  write_snapshot(out);
  std::vector<core::AttemptEvent> open;
  tracker_.flush_open(open);
  if (slabs_) {
    StateWriter w;
    w.put_vector(open);
    const auto blobs = slabs_->gather(w.bytes());
    open = concatenated<core::AttemptEvent>(blobs);
  }
  if (root()) out->append(std::span<const core::AttemptEvent>(open));
  report();
}

namespace {
// Checkpoint layouts. 4: as 3, with each open attempt's kind (core::AttemptKind) set. 3: begins with this
// tag, then the slab edges of the layout that wrote it (none for an undivided run). 2 (sift before
// 2026-12-17): the same without the edges. 1 (untagged, before 2026-12-15): its counters carried three clocks
// that nothing read, and the state ended with the feed positions, never read either. All are still read, so
// that a run checkpointed by an older build resumes.
constexpr std::array<char, 8> kStateTag4 = {'s', 'i', 'f', 't', 's', 't', '0', '4'};
constexpr std::array<char, 8> kStateTag3 = {'s', 'i', 'f', 't', 's', 't', '0', '3'};
constexpr std::array<char, 8> kStateTag2 = {'s', 'i', 'f', 't', 's', 't', '0', '2'};
struct CountersLayout1 {
  double feed_debt_kg;
  double unused_clocks[3];
  std::uint64_t next_id;
};
int layout_of(std::span<const std::byte> state) {
  auto is = [&](const std::array<char, 8>& tag) {
    return state.size() >= tag.size() && std::memcmp(state.data(), tag.data(), tag.size()) == 0;
  };
  return is(kStateTag4) ? 4 : is(kStateTag3) ? 3 : is(kStateTag2) ? 2 : 1;
}
}  // namespace

// Layout-free: part 0 writes the whole screen as an undivided run would hold it (the engine's own save
// gathers the spheres; the counts of what left are summed over the parts; each sphere's attempt state
// comes from the part that owns it), and any layout reads it.
std::vector<std::byte> ScreenSimulation::save() {
  StateWriter w;
  w.put(kStateTag4);
  w.put_vector(slab_bounds());
  engine_.save(w);       // collective: a rebuild, which may move spheres between parts ...
  hand_over_attempts();  // ... with their attempt states
  std::vector<std::int64_t> under = under_, over = over_;
  std::vector<AttemptTracker::State> states(tracker_.state().begin(), tracker_.state().end());
  if (slabs_) {
    std::vector<std::uint64_t> ids;
    std::vector<AttemptTracker::State> own;
    const auto& p = engine_.particles();
    for (std::size_t i = 0; i < engine_.owned_count(); ++i) {
      ids.push_back(p.id[i]);
      own.push_back(tracker_.state_of(p.id[i]));
    }
    StateWriter mine;
    mine.put_vector(under_);
    mine.put_vector(over_);
    mine.put_vector(ids);
    mine.put_vector(own);
    const auto blobs = slabs_->gather(mine.bytes());
    if (!root()) return std::move(w.bytes());  // part 0's bytes are the state
    states.resize(std::max<std::size_t>(states.size(), counters_.next_id));
    for (std::size_t k = 1; k < blobs.size(); ++k) {
      StateReader r(blobs[k]);
      for (auto* total : {&under, &over}) {
        const auto v = r.get_vector<std::int64_t>();
        for (std::size_t c = 0; c < total->size() && c < v.size(); ++c) (*total)[c] += v[c];
      }
      const auto part_ids = r.get_vector<std::uint64_t>();
      const auto part_states = r.get_vector<AttemptTracker::State>();
      for (std::size_t q = 0; q < part_ids.size(); ++q) {
        if (part_ids[q] >= states.size()) states.resize(part_ids[q] + 1);
        states[part_ids[q]] = part_states[q];
      }
    }
  }
  std::ostringstream rng;
  rng << rng_;
  w.put_string(rng.str());
  w.put(counters_);
  w.put_vector(fed_);
  w.put_vector(under);
  w.put_vector(over);
  w.put_vector(fed_time_);
  w.put_vector(states);
  return std::move(w.bytes());
}

void ScreenSimulation::load(std::span<const std::byte> state) {
  std::vector<std::byte> bytes(state.begin(), state.end());
  if (slabs_) slabs_->broadcast(bytes);  // part 0 read the run file
  const int layout = layout_of(bytes);
  StateReader r(layout >= 2 ? std::span<const std::byte>(bytes).subspan(kStateTag3.size())
                            : std::span<const std::byte>(bytes));
  if (layout >= 3) {
    // The writer's edges when it had as many parts (the run then continues bit for bit), else even ones.
    const auto saved = r.get_vector<double>();
    if (slabs_)
      slabs_->set_bounds(saved.size() == static_cast<std::size_t>(slabs_->parts()) + 1
                             ? saved
                             : even_bounds(slabs_->parts()));
  }
  engine_.load(r);
  std::istringstream rng(r.get_string());
  rng >> rng_;
  if (layout >= 2) {
    counters_ = r.get<Counters>();
  } else {
    const auto old = r.get<CountersLayout1>();
    counters_ = {old.feed_debt_kg, old.next_id};
  }
  fed_ = r.get_vector<std::int64_t>();
  under_ = r.get_vector<std::int64_t>();
  over_ = r.get_vector<std::int64_t>();
  fed_time_ = r.get_vector<double>();
  if (layout == 1) r.get_vector<double>();  // layout 1's feed positions
  auto states = r.get_vector<AttemptTracker::State>();
  if (!r.done()) throw std::runtime_error("checkpoint: unexpected trailing data");
  // Before layout 4 the kind's byte was the struct's padding: an attempt open at the checkpoint is of no
  // known kind (and the run's statistics by kind are then not given, stats: compute_attempt_stats).
  if (layout < 4)
    for (auto& st : states) st.current.kind = core::AttemptKind::kUnknown;
  if (slabs_) {
    // Part 0 feeds and keeps the totals of what left; a part tracks the attempts of its own spheres only.
    if (!root()) {
      std::fill(fed_.begin(), fed_.end(), 0);
      std::fill(under_.begin(), under_.end(), 0);
      std::fill(over_.begin(), over_.end(), 0);
    }
    std::vector<AttemptTracker::State> own(states.size());
    const auto& p = engine_.particles();
    for (std::size_t i = 0; i < engine_.owned_count(); ++i)
      if (p.id[i] < states.size()) own[p.id[i]] = states[p.id[i]];
    states.swap(own);
    handed_builds_ = engine_.neighbor_builds();
  }
  tracker_.restore(states);
  resumed_step_ = engine_.step_count();
}

}  // namespace sift::dem
