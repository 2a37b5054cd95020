#include "sift/dem/passage_probe.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <exception>
#include <limits>
#include <queue>
#include <random>
#include <string>

#include "sift/core/contact_time.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/random.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/attempt_tracker.hpp"
#include "sift/dem/engine.hpp"
#include "sift/stats/attempt_stats.hpp"

namespace sift::dem {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require(bool ok, const char* field, double value, const char* allowed) {
  if (!ok) throw core::InputError(field, std::to_string(value), allowed);
}

void validate(const PassageProbeOptions& o, double diameter) {
  require(diameter > 0 && diameter <= 1.0, "passage.diameter", diameter, "(0, 1] m");
  require(o.trials >= 1 && o.trials <= 100'000'000, "passage.trials", static_cast<double>(o.trials),
          "1..1e8");
  require(o.threads >= 1 && o.threads <= 1024, "passage.threads", o.threads, "1..1024");
  require(o.max_attempts >= 1, "passage.max_attempts", o.max_attempts, ">= 1");
  require(o.max_time_s > 0 && o.max_time_s <= 1e3, "passage.max_time_s", o.max_time_s, "(0, 1000] s");
  require(o.rest_speed_m_s >= 0, "passage.rest_speed_m_s", o.rest_speed_m_s, ">= 0 (0: never at rest)");
  require(o.rest_time_s > 0, "passage.rest_time_s", o.rest_time_s, "> 0 s");
}

std::mt19937_64 stream_for(std::uint64_t seed, double diameter) {
  const auto bits = std::bit_cast<std::uint64_t>(diameter);
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(bits), static_cast<std::uint32_t>(bits >> 32)};
  return std::mt19937_64(seq);
}

DeckMotion probe_motion(const core::ScreenDesign& d, bool static_deck) {
  if (static_deck || d.amplitude <= 0.0 || d.frequency_hz <= 0.0) return DeckMotion{};
  return {d.amplitude, d.frequency_hz, d.vibration_angle_rad};
}

/// The fastest approach to the deck a trial can have: the fall from the drop height with the inlet
/// speed, plus the deck's peak speed.
double impact_speed(const core::Case& c, const PassageProbeOptions& o) {
  const double g = core::units::kGravity;
  const double fall =
      std::sqrt(c.feed.inlet_speed_m_s * c.feed.inlet_speed_m_s + 2.0 * g * c.feed.drop_height);
  const DeckMotion m = probe_motion(c.design, o.static_deck);
  return fall + m.amplitude * m.omega();
}

/// Release rows: the whole lattice cells [j p_y, (j + 1) p_y) of the middle 80 % of the deck, so that the
/// release area holds a whole number of hole cells and no sphere starts within 10 % of either end.
void release_rows(const PerforatedDeck& deck, double pitch_y, double& y_lo, double& y_hi) {
  const double length = deck.length();
  int lo = static_cast<int>(std::ceil(0.1 * length / pitch_y));
  int hi = std::min(static_cast<int>(std::floor(0.9 * length / pitch_y)), deck.holes_y());
  if (hi <= lo) {  // a deck of a few pitches: all its holed rows
    lo = 0;
    hi = deck.holes_y();
  }
  if (hi <= lo) {  // no holes at all: anywhere in the middle (nothing passes)
    y_lo = 0.1 * length;
    y_hi = 0.9 * length;
    return;
  }
  y_lo = lo * pitch_y;
  y_hi = hi * pitch_y;
}

}  // namespace

double passage_time_step(const core::Case& c, double diameter, const PassageProbeOptions& o) {
  const double v = std::max(c.run.max_impact_speed_m_s, impact_speed(c, o));
  const core::TimeStepLimits limits = core::time_step_limits(c.material, diameter, v);
  // A probe follows one sphere's bounces, where a contact's restitution error is not averaged over a
  // bed: at most the step that resolves a contact of the case's finest sphere (core/contact_time.hpp),
  // even where the case's bed default is coarser (docs/physics.md, "Time step").
  const double resolved =
      core::time_step_limits(c.material, core::smallest_diameter(c.feed), c.run.max_impact_speed_m_s)
          .resolved;
  const double dt =
      std::isfinite(resolved) && resolved > 0 ? std::min(c.run.time_step_s, resolved) : c.run.time_step_s;
  return (dt > 0.0 && dt <= limits.stability) ? dt : limits.resolved;
}

namespace {

/// What every trial of one diameter shares.
struct Probe {
  const core::Case& c;
  const PassageProbeOptions& o;
  PerforatedDeck deck;
  EngineConfig cfg;
  double radius = 0, dt = 0;
  double pass_below = 0;  // centre height in the deck frame below which a sphere has passed
  std::int64_t limit_steps = 0, rest_steps = 0;
  double rest_speed2 = 0;
  bool deck_static = false;
};

/// A sphere's state at some step (engine frame, velocities synchronized): its release, or where it enters
/// an engine after a flight.
struct Entry {
  std::int64_t step = 0;
  Vec3 x, v, w;
};

/// The first tau > 0 at which a tau^2 + b tau + c reaches 0, given c > 0 (+inf if it never does); 0 if
/// c <= 0.
double first_root(double a, double b, double c) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (!(c > 0.0)) return 0.0;
  if (a == 0.0) return b < 0.0 ? -c / b : kInf;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return kInf;  // a > 0 and the parabola stays above 0
  // The two roots without cancellation: q / a and c / q (q != 0, as c != 0).
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  const double r1 = q / a, r2 = c / q;
  const double lo = std::min(r1, r2), hi = std::max(r1, r2);
  if (lo > 0.0) return lo;
  if (hi > 0.0) return hi;
  return kInf;
}

/// Flights shorter than this many steps are stepped in the engine: leaving and entering it cost a rebuild.
constexpr std::int64_t kMinFlightSteps = 16;

/// The trials of one group, run in one engine of their own (ids local to the group: 0 .. n-1).
///
/// Free flight. A sphere that touches nothing feels only gravity, and under a constant acceleration g
/// velocity Verlet gives x_n = x0 + n dt v0 + (n dt)^2 g / 2 and v_n = v0 + n dt g exactly but for
/// rounding, and leaves the spin alone. So a sphere that certainly cannot touch the deck for a while is
/// taken out of the engine, its flight computed in closed form, and it re-enters one step before it
/// could touch. It cannot touch (engine frame, whatever the deck's phase) while
///   - its lowest point is more than the deck's normal amplitude plus `margin` above the top plane, and it
///     is as far from the back wall and the discharge end (a parabola: exact); or
///   - its centre is in a hole's column, farther than R + margin (plus the deck's amplitude along Y for
///     the walls across Y) from each wall: nothing else is near there, at any height (exact); or
///   - it moves less than its clearance: the distance from its centre to the deck's solid (to a superset
///     of it: the four half-slab walls of the hole whose column it is in, or the plate straight below or
///     above it, and the back wall), less R, the deck's amplitude and `margin`, bounded by
///     |v| t + |g| t^2 / 2 (a bound, used piece by piece).
/// `margin` (1e-4 R) is over ten thousand times the rounding by which the closed form and the stepped
/// trajectory differ, so that this changes no contact. The probe's per-step rules (attempts, passage, limits)
/// are applied to the closed-form states, at every step where they could act. Runs of steps over which
/// nothing they look at can change are applied once, at their first step: whether the lowest point is
/// below the top plane or beyond the attempt gap, whether the centre is below the passage depth or past
/// the discharge end, and the hole looked up. AttemptTracker changes state only when one of these does (an
/// attempt opens at the plane, closes beyond the gap or in another hole's column, passes), so the attempt
/// counts are those of the stepped flight; and nothing touches the deck in flight, so the rest rule only
/// restarts.
class Group {
 public:
  Group(const Probe& p, std::span<const std::size_t> ids, std::span<const Entry> releases,
        std::span<PassageTrial> trials)
      : p_(p), ids_(ids), releases_(releases), trials_(trials), engine_(p.cfg, p.deck) {
    const DeckMotion& m = p.cfg.motion;
    az_ = std::abs(m.amplitude * m.direction().z);
    ay_ = std::abs(m.amplitude * m.direction().y);
    margin_ = 1e-4 * p.radius;
  }

  void run();

 private:
  void finish(std::size_t j, TrialOutcome out, TrialStop stop, double t, double y, std::int32_t attempts,
              bool open) {
    PassageTrial& tr = trials_[ids_[j]];
    tr.outcome = out;
    tr.stop = stop;
    tr.attempts = attempts;
    tr.closed_attempts = attempts - (open ? 1 : 0);
    tr.end_time_s = t;
    tr.end_y = y;
    ++resolved_;
  }
  /// The deck's displacement and velocity at time t (a static deck spares the sines).
  Vec3 shift(double t) const { return p_.deck_static ? Vec3{} : p_.cfg.motion.displacement(t); }
  Vec3 deck_velocity(double t) const { return p_.deck_static ? Vec3{} : p_.cfg.motion.velocity(t); }
  /// The engine time after step k: the engine is stepped from the clock (k - 1) dt.
  double time_of(std::int64_t k) const { return static_cast<double>(k - 1) * p_.dt + p_.dt; }
  std::int64_t release_step(std::size_t j) const { return releases_[ids_[j]].step; }
  /// Whole steps before tau, one short of it; capped (the time limit comes first anyway).
  std::int64_t steps_before(double tau) const {
    const double steps = std::floor(tau / p_.dt) - 1.0;
    return steps > 0.0 ? static_cast<std::int64_t>(std::min(steps, static_cast<double>(p_.limit_steps + 1)))
                       : 0;
  }
  /// The closed-form state k steps into the flight from e.
  Entry at(const Entry& e, std::int64_t k) const {
    const double tk = static_cast<double>(k) * p_.dt;
    Entry s{e.step + k, e.x + tk * e.v + (0.5 * tk * tk) * p_.cfg.gravity, e.v + tk * p_.cfg.gravity, e.w};
    p_.cfg.box.wrap_position(s.x);
    return s;
  }

  /// The probe's rules for sphere j after a step, given its centre x (deck frame) and velocity v relative
  /// to the deck: true when its trial ends (finish() called).
  bool rules(std::size_t j, std::int64_t step, double t, const Vec3& x, const Vec3& v, int touches);
  bool rules_at(std::size_t j, const Entry& s) {
    const double t = time_of(s.step);
    return rules(j, s.step, t, s.x - shift(t), s.v - deck_velocity(t), 0);
  }
  /// Steps from state s for which the sphere certainly touches nothing (the three cases above).
  std::int64_t horizon(const Entry& s) const;
  double window_time(const Vec3& x, const Vec3& v) const;
  double clearance(const Vec3& x) const;
  /// Whether none of what the rules look at can change over steps k1 .. k2 of the flight from e.
  bool quiet(const Entry& e, std::int64_t k1, std::int64_t k2) const;
  /// Applies the rules over steps k1 .. k2 of the flight from e; true when the trial ends.
  bool walk(std::size_t j, const Entry& e, std::int64_t k1, std::int64_t k2);
  /// Sphere j, touching nothing, at state e: flies it, and either ends its trial or schedules its entry.
  /// False (nothing done) when the flight is too short to leave the engine for.
  bool fly(std::size_t j, const Entry& e, bool in_engine);

  const Probe& p_;
  std::span<const std::size_t> ids_;
  std::span<const Entry> releases_;
  std::span<PassageTrial> trials_;
  Engine engine_;
  double az_ = 0, ay_ = 0, margin_ = 0;
  AttemptTracker tracker_;  // the full simulation's attempt definition and gap
  std::vector<AttemptEvent> events_;
  std::vector<Entry> next_;                              // where each waiting sphere enters
  std::vector<std::int64_t> rest_since_;                 // step since which the sphere is at rest, or -1
  using Pending = std::pair<std::int64_t, std::size_t>;  // (entry step, j), earliest first
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> pending_;
  std::size_t resolved_ = 0;
};

bool Group::rules(std::size_t j, std::int64_t step, double t, const Vec3& x, const Vec3& v, int touches) {
  const double r = p_.radius;
  const PerforatedDeck::Fate fate = p_.deck.fate(x, r);
  if (fate == PerforatedDeck::Fate::kPassed) {
    finish(j, TrialOutcome::kPassed, TrialStop::kNone, t, x.y, tracker_.passed(t, j, events_), false);
    events_.clear();
    return true;
  }
  if (fate == PerforatedDeck::Fate::kOversize) {
    finish(j, TrialOutcome::kLeft, TrialStop::kNone, t, x.y, tracker_.left(j, events_), false);
    events_.clear();
    return true;
  }
  // As the full simulation: the hole is looked up only within the attempt gap of the top plane.
  const std::int64_t hole = x.z - r <= tracker_.gap(r) ? p_.deck.hole_at(x.x, x.y) : -1;
  tracker_.observe(t, j, 0, x, v, r, hole, events_);
  events_.clear();  // the probe needs only the per-trial counts the tracker returns
  const std::int32_t a = tracker_.attempts(j);
  const bool open = tracker_.in_attempt(j);
  TrialStop stop = TrialStop::kNone;
  if (a > p_.o.max_attempts || (a == p_.o.max_attempts && !open)) {
    stop = TrialStop::kAttempts;
  } else if (p_.deck_static && touches > 0 && norm2(v) < p_.rest_speed2) {
    if (rest_since_[j] < 0) rest_since_[j] = step;
    if (step - rest_since_[j] >= p_.rest_steps) stop = TrialStop::kRest;
  } else {
    rest_since_[j] = -1;
  }
  if (stop == TrialStop::kNone && step - release_step(j) >= p_.limit_steps) stop = TrialStop::kTime;
  if (stop == TrialStop::kNone) return false;
  // At rest the open attempt has failed (the sphere can no longer pass); cut by a limit it is unfinished,
  // and censored.
  finish(j, TrialOutcome::kUnresolved, stop, t, x.y, tracker_.left(j, events_),
         open && stop != TrialStop::kRest);
  events_.clear();
  return true;
}

double Group::window_time(const Vec3& x, const Vec3& v) const {
  const PerforatedDeck& d = p_.deck;
  const std::int64_t hole = d.hole_at(x.x, x.y);
  if (hole < 0) return 0.0;
  const int i = static_cast<int>(hole % d.holes_x()), k = static_cast<int>(hole / d.holes_x());
  const double clear = p_.radius + margin_;
  const double x0 = d.hole_x0(i), x1 = x0 + d.aperture_x(), y0 = d.hole_y0(k), y1 = y0 + d.aperture_y();
  const double gy = p_.cfg.gravity.y;  // gravity has no X component
  double tau = first_root(0.0, v.x, x.x - x0 - clear);
  tau = std::min(tau, first_root(0.0, -v.x, x1 - x.x - clear));
  tau = std::min(tau, first_root(0.5 * gy, v.y, x.y - y0 - clear - ay_));
  tau = std::min(tau, first_root(-0.5 * gy, -v.y, y1 - x.y - clear - ay_));
  return tau;
}

double Group::clearance(const Vec3& x) const {
  const PerforatedDeck& d = p_.deck;
  const double length = d.length();
  if (!(x.y > 0.0 && x.y < length)) return 0.0;  // behind the back wall or past the end: no flight
  const double t = d.thickness();
  const double ez = x.z > 0.0 ? x.z : (x.z < -t ? -t - x.z : 0.0);  // from the slab -t <= z <= 0
  double dist = ez;  // over solid plate: the plate straight below or above is the nearest solid
  const std::int64_t hole = d.hole_at(x.x, x.y);
  if (hole >= 0) {  // in a hole's column: the nearest of its four half-slab walls
    const int i = static_cast<int>(hole % d.holes_x()), k = static_cast<int>(hole / d.holes_x());
    const double x0 = d.hole_x0(i), y0 = d.hole_y0(k);
    const double s = std::min({x.x - x0, x0 + d.aperture_x() - x.x, x.y - y0, y0 + d.aperture_y() - x.y});
    dist = std::sqrt(s * s + ez * ez);
  }
  dist = std::min({dist, x.y, length - x.y});  // the back wall; and the end, where the sphere would leave
  return dist - p_.radius - p_.cfg.motion.amplitude - margin_;
}

std::int64_t Group::horizon(const Entry& s) const {
  const Vec3 g = p_.cfg.gravity;
  const double r = p_.radius;
  double tau = 0;
  if (s.x.z - r > az_ + margin_) {  // above the deck: a parabola
    tau = first_root(0.5 * g.z, s.v.z, s.x.z - (r + az_ + margin_));
    tau = std::min(tau, first_root(0.5 * g.y, s.v.y, s.x.y - (r + ay_ + margin_)));  // back wall
    tau = std::min(tau, first_root(-0.5 * g.y, -s.v.y, p_.deck.length() - ay_ - margin_ - s.x.y));  // end
    if (std::isfinite(tau)) {  // coming down into a hole's column clear of its walls: on into the column
      Vec3 x = s.x + tau * s.v + (0.5 * tau * tau) * g;
      p_.cfg.box.wrap_position(x);
      tau += window_time(x, s.v + tau * g);
    }
  } else {
    tau = window_time(s.x, s.v);
  }
  // The clearance bound: |v| t + |g| t^2 / 2 < clearance.
  const double c = clearance(s.x);
  if (c > 0.0) tau = std::max(tau, first_root(-0.5 * norm(g), -norm(s.v), c));
  return steps_before(tau);
}

bool Group::quiet(const Entry& e, std::int64_t k1, std::int64_t k2) const {
  constexpr double kEps = 1e-10;  // m: far above the rounding of the closed form, far below anything else
  const Vec3 g = p_.cfg.gravity;
  const double t1 = static_cast<double>(k1) * p_.dt, t2 = static_cast<double>(k2) * p_.dt;
  // Range of a + b t + c t^2 over [t1, t2].
  auto range = [&](double a, double b, double c, double& lo, double& hi) {
    const double f1 = a + t1 * b + (t1 * t1) * c, f2 = a + t2 * b + (t2 * t2) * c;
    lo = std::min(f1, f2);
    hi = std::max(f1, f2);
    if (c != 0.0) {
      const double tv = -b / (2.0 * c);
      if (tv > t1 && tv < t2) {
        const double fv = a + tv * b + (tv * tv) * c;
        lo = std::min(lo, fv);
        hi = std::max(hi, fv);
      }
    }
  };
  double zlo = 0, zhi = 0, ylo = 0, yhi = 0;
  range(e.x.z, e.v.z, 0.5 * g.z, zlo, zhi);
  range(e.x.y, e.v.y, 0.5 * g.y, ylo, yhi);
  zlo -= az_ + kEps;  // deck frame, whatever the phase
  zhi += az_ + kEps;
  ylo -= ay_ + kEps;
  yhi += ay_ + kEps;
  const double r = p_.radius;
  const double gap = r + tracker_.gap(r);
  for (double level : {r, gap, p_.pass_below})  // the attempt's top plane and gap; passage
    if (zlo <= level && zhi >= level) return false;
  if (yhi >= p_.deck.length()) return false;  // may leave
  if (zlo > gap) return true;                 // no hole is looked up
  // The hole looked up must stay the same: the centre stays inside one hole's column, or over solid plate.
  const PerforatedDeck& d = p_.deck;
  const Entry s = at(e, k1);
  const double dx = static_cast<double>(k2 - k1) * p_.dt * e.v.x;  // gravity has no X component
  const double xlo = s.x.x + std::min(0.0, dx) - kEps, xhi = s.x.x + std::max(0.0, dx) + kEps;
  const std::int64_t hole = d.hole_at(s.x.x, s.x.y - shift(time_of(s.step)).y);
  if (hole < 0) {  // over solid plate: no hole's column may reach into the box
    const double px = p_.c.design.pitch_x(), py = p_.c.design.pitch_y();
    const double fx0 = std::floor((xlo - d.hole_x0(0)) / px), fx1 = std::floor((xhi - d.hole_x0(0)) / px);
    const double fy0 = std::floor((ylo - d.hole_y0(0)) / py), fy1 = std::floor((yhi - d.hole_y0(0)) / py);
    if (fx1 - fx0 > 2.0 || fy1 - fy0 > 2.0) return false;  // a wide box: not worth the look
    for (double fy = std::max(fy0, 0.0); fy <= std::min(fy1, d.holes_y() - 1.0); fy += 1.0) {
      const double y0 = d.hole_y0(0) + fy * py;
      if (!(ylo < y0 + d.aperture_y() && yhi > y0)) continue;
      for (double fx = fx0; fx <= fx1; fx += 1.0) {  // every column exists across X (periodic)
        const double x0 = d.hole_x0(0) + fx * px;
        if (xlo < x0 + d.aperture_x() && xhi > x0) return false;
      }
    }
    return true;
  }
  const int i = static_cast<int>(hole % d.holes_x()), k = static_cast<int>(hole / d.holes_x());
  return xlo > d.hole_x0(i) && xhi < d.hole_x0(i) + d.aperture_x() && ylo > d.hole_y0(k) &&
         yhi < d.hole_y0(k) + d.aperture_y();
}

bool Group::walk(std::size_t j, const Entry& e, std::int64_t k1, std::int64_t k2) {
  if (k1 == k2 || quiet(e, k1, k2)) {
    if (rules_at(j, at(e, k1))) return true;
    // Over the rest of a quiet run only the time limit can act.
    const std::int64_t limit = release_step(j) + p_.limit_steps - e.step;
    return limit > k1 && limit <= k2 && rules_at(j, at(e, limit));
  }
  const std::int64_t mid = k1 + (k2 - k1) / 2;
  return walk(j, e, k1, mid) || walk(j, e, mid + 1, k2);
}

bool Group::fly(std::size_t j, const Entry& e, bool in_engine) {
  const std::int64_t to_limit = release_step(j) + p_.limit_steps - e.step;  // the rules stop it there
  std::int64_t n = 0;
  while (n < to_limit) {
    const std::int64_t h = horizon(at(e, n));
    if (h <= 0) break;
    n = std::min(n + h, to_limit);
  }
  if (in_engine && n < kMinFlightSteps) return false;
  if (n > 0 && walk(j, e, 1, n)) return true;
  next_[j] = at(e, n);
  pending_.push({next_[j].step, j});
  return true;
}

void Group::run() {
  const std::size_t n = ids_.size();
  if (n == 0) return;
  tracker_.reserve(n);
  next_.resize(n);
  rest_since_.assign(n, -1);
  // The releases: every sphere starts in flight (its lowest point the drop height above the deck).
  for (std::size_t j = 0; j < n; ++j) fly(j, releases_[ids_[j]], false);
  // One step of the empty engine leaves it lagging velocities half a step (leapfrog): every sphere then
  // enters the same way (Engine::add).
  engine_.step();
  const double r = p_.radius;
  const double dt = p_.dt;
  const double density = p_.c.material.density_kg_m3;
  const Vec3 half_kick = (0.5 * dt) * p_.cfg.gravity;

  while (resolved_ < n) {
    if (engine_.live_count() == 0) {  // nothing near the deck until the next entry: jump the clock
      const std::int64_t s = pending_.top().first;
      engine_.set_clock(static_cast<double>(s) * dt, s);
    }
    while (!pending_.empty() && pending_.top().first <= engine_.step_count()) {
      const std::size_t j = pending_.top().second;
      pending_.pop();
      const Entry& e = next_[j];
      engine_.add({e.x, e.v, e.w, r, density, static_cast<std::uint64_t>(j), 0});
    }
    // The clock after step k is time_of(k), whatever the engine's history (jumps, entries).
    engine_.set_clock(static_cast<double>(engine_.step_count()) * dt, engine_.step_count());
    engine_.step();

    const Particles& pt = engine_.particles();
    const double t = engine_.time();
    const Vec3 s = shift(t), deck_v = deck_velocity(t);
    const std::int64_t step = engine_.step_count();
    for (std::size_t i = 0; i < pt.size(); ++i) {
      if (!engine_.alive(i)) continue;
      const std::size_t j = pt.id[i];
      const int touches = pt.deck_touches[i];
      if (touches > 0) trials_[ids_[j]].touched_deck = true;
      if (rules(j, step, t, pt.x[i] - s, pt.v[i] - deck_v, touches)) {
        engine_.remove(i);  // slots stay valid until the next step's rebuild
        continue;
      }
      // Touching nothing now (so no load: the synchronized velocity is half a kick of gravity ahead).
      if (touches == 0 && fly(j, {step, pt.x[i], pt.v[i] + half_kick, pt.w[i]}, true)) engine_.remove(i);
    }
  }
}

}  // namespace

PassageResult run_passage_probe(const core::Case& c, double diameter, const PassageProbeOptions& o) {
  validate(o, diameter);
  const core::ScreenDesign& design = c.design;
  Probe p{c, o, PerforatedDeck(design), {}};
  p.radius = 0.5 * diameter;
  const double g = core::units::kGravity;
  p.dt = passage_time_step(c, diameter, o);

  EngineConfig& cfg = p.cfg;
  cfg.pair_law = ContactLaw{};  // identically zero, and not even searched for: trials do not interact
  cfg.skip_pairs = true;
  cfg.deck_law = ContactLaw::between(c.material, c.deck_surface);
  cfg.gravity = o.vertical ? Vec3{0.0, 0.0, -g} : deck_frame_gravity(design.incline_rad);
  cfg.time_step = p.dt;
  cfg.skin = c.run.skin;
  cfg.box = {design.width, 0.0};
  cfg.motion = probe_motion(design, o.static_deck);
  cfg.threads = 1;  // trials run in parallel, each engine on one thread

  p.limit_steps = static_cast<std::int64_t>(std::ceil(o.max_time_s / p.dt));
  // A resting sphere on a moving deck is not at rest in the deck frame for long, and may still be shaken
  // through: the rest rule is for static decks only.
  p.deck_static = cfg.motion.amplitude == 0.0;
  p.rest_speed2 = o.rest_speed_m_s * o.rest_speed_m_s;
  p.rest_steps = static_cast<std::int64_t>(std::ceil(o.rest_time_s / p.dt));
  p.pass_below = p.deck.pass_level(p.radius);

  // Draw every trial before simulating any, three numbers each whatever the mode, so that a seed gives
  // the same positions with and without --static / --vertical.
  std::mt19937_64 rng = stream_for(o.seed, diameter);
  double y_lo = 0, y_hi = 0;
  release_rows(p.deck, design.pitch_y(), y_lo, y_hi);
  const double period = cfg.motion.period();
  const auto n = static_cast<std::size_t>(o.trials);
  std::vector<PassageTrial> trials(n);
  std::vector<Entry> releases(n);
  const Vec3 inlet{0.0, 0.0, -c.feed.inlet_speed_m_s};
  for (std::size_t k = 0; k < n; ++k) {
    PassageTrial& tr = trials[k];
    tr.x = core::uniform01(rng) * design.width;
    tr.y = y_lo + core::uniform01(rng) * (y_hi - y_lo);
    const double phase_time = core::uniform01(rng) * period;
    const std::int64_t s = std::llround(phase_time / p.dt);
    tr.release_time_s = static_cast<double>(s) * p.dt;
    const Vec3 shift = cfg.motion.displacement(tr.release_time_s);
    releases[k] = {s, {tr.x, tr.y + shift.y, shift.z + c.feed.drop_height + p.radius}, inlet, {}};
  }

  // Vertical drops on a static deck over solid plate. The nearest solid point of a centre over plate is
  // straight below it (PerforatedDeck::touches: one top-face touch, normal +Z), and gravity and the inlet
  // velocity are along -Z too: the tangential velocity at the contact is exactly zero, so no tangential
  // force, no spin and no horizontal motion ever arise, and the sphere stays over the same point. Its
  // heights, speeds, forces and attempt events are then those of any other sphere released over plate, bit
  // for bit (all start at the same height and speed, at step 0): it bounces and comes to rest on the plate
  // without ever passing. One of them is simulated and the others take its outcome.
  std::vector<std::size_t> landers, ids;
  for (std::size_t k = 0; k < n; ++k) {
    const PassageTrial& tr = trials[k];
    const bool on_plate = o.vertical && p.deck_static && o.share_plate_landings && tr.y >= p.radius &&
                          tr.y <= p.deck.length() && p.deck.hole_at(tr.x, tr.y) < 0;
    (on_plate ? landers : ids).push_back(k);
  }
  if (!landers.empty()) {
    Group(p, std::span(landers).first(1), releases, trials).run();
    const PassageTrial& first = trials[landers[0]];
    for (std::size_t j = 1; j < landers.size(); ++j) {
      PassageTrial& tr = trials[landers[j]];
      tr.outcome = first.outcome;
      tr.stop = first.stop;
      tr.attempts = first.attempts;
      tr.closed_attempts = first.closed_attempts;
      tr.touched_deck = first.touched_deck;
      tr.end_time_s = tr.release_time_s + (first.end_time_s - first.release_time_s);
      tr.end_y = tr.y;
    }
  }

  // The others in fixed groups of consecutive releases, one engine each, on `threads` threads: the groups
  // do not depend on the thread count, and a trial's result does not even depend on its group.
  std::stable_sort(ids.begin(), ids.end(),
                   [&](std::size_t a, std::size_t b) { return releases[a].step < releases[b].step; });
  constexpr std::size_t kGroup = 256;
  const auto groups = static_cast<std::int64_t>((ids.size() + kGroup - 1) / kGroup);
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1) num_threads(o.threads)
  for (std::int64_t gi = 0; gi < groups; ++gi) {
    const std::size_t lo = static_cast<std::size_t>(gi) * kGroup;
    try {
      Group(p, std::span(ids).subspan(lo, std::min(kGroup, ids.size() - lo)), releases, trials).run();
    } catch (...) {
#pragma omp critical(sift_passage_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);

  PassageResult r;
  r.diameter = diameter;
  r.trials = o.trials;
  r.time_step_s = p.dt;
  r.geometric_probability = design.geometric_probability(diameter);
  std::int64_t attempts_sum = 0;
  std::int64_t travel_attempts = 0;
  double travel = 0;
  std::vector<core::AttemptHistory> histories(n);
  for (std::size_t k = 0; k < n; ++k) {
    const PassageTrial& tr = trials[k];
    histories[k] = {tr.closed_attempts, tr.outcome == TrialOutcome::kPassed};
    switch (tr.outcome) {
      case TrialOutcome::kPassed:
        ++r.passed;
        attempts_sum += tr.attempts;
        if (tr.attempts == 1) ++r.passed_first_attempt;
        if (!tr.touched_deck) ++r.passed_no_contact;
        break;
      case TrialOutcome::kLeft:
        ++r.left;
        break;
      case TrialOutcome::kUnresolved:
        ++r.unresolved;
        r.stopped_by_attempts += tr.stop == TrialStop::kAttempts;
        r.stopped_by_time += tr.stop == TrialStop::kTime;
        r.stopped_at_rest += tr.stop == TrialStop::kRest;
        break;
    }
    if (tr.outcome != TrialOutcome::kUnresolved) {  // as the full simulation: particles that left the deck
      travel_attempts += tr.attempts;
      travel += tr.end_y - tr.y;
    }
  }
  const double nt = static_cast<double>(r.trials);
  r.p_pass = static_cast<double>(r.passed) / nt;
  r.p_first_attempt = static_cast<double>(r.passed_first_attempt) / nt;
  r.p_no_contact = static_cast<double>(r.passed_no_contact) / nt;
  const core::Interval ci = core::wilson_interval(r.passed_first_attempt, r.trials);
  r.p_ci_low = ci.low;
  r.p_ci_high = ci.high;
  const core::Interval cn = core::wilson_interval(r.passed_no_contact, r.trials);
  r.p_no_contact_ci_low = cn.low;
  r.p_no_contact_ci_high = cn.high;
  r.mean_attempts_to_pass =
      r.passed > 0 ? static_cast<double>(attempts_sum) / static_cast<double>(r.passed) : kNaN;

  const core::ClusteredRate rate = core::clustered_rate(histories);
  r.attempts = rate.attempts;
  r.p_per_attempt = rate.estimate;
  r.p_per_attempt_ci_low = rate.ci_low;
  r.p_per_attempt_ci_high = rate.ci_high;
  r.p_dispersion = rate.dispersion;
  core::LifeTable life = core::life_table(histories);
  r.hazard = std::move(life.rows);
  r.constant_hazard_p_value = life.constant_hazard_p_value;
  r.constant_hazard_dof = life.constant_hazard_dof;
  // Vertical drops on a static deck have nothing that moves a sphere along the deck: their travel is a sum
  // of rim kicks either way, symmetric about 0, and a ratio to it would be noise (not 0: see the doc).
  const bool no_drive = o.vertical && p.deck_static;
  r.attempts_per_m = travel > 0 && !no_drive ? static_cast<double>(travel_attempts) / travel : kNaN;
  if (o.keep_trials) r.trials_detail = std::move(trials);
  return r;
}

std::vector<PassageResult> run_passage_probe(const core::Case& c, std::span<const double> diameters,
                                             const PassageProbeOptions& o) {
  std::vector<PassageResult> out;
  out.reserve(diameters.size());
  for (double d : diameters) out.push_back(run_passage_probe(c, d, o));
  return out;
}

}  // namespace sift::dem
