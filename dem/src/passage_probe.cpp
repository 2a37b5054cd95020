#include "sift/dem/passage_probe.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>

#include "sift/core/attempt_stats.hpp"
#include "sift/core/contact_time.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/attempt_tracker.hpp"
#include "sift/dem/engine.hpp"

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

/// Uniform in [0, 1) from the top 53 bits: unlike std::uniform_real_distribution, the same on every
/// standard library, so a seed names the same trials everywhere.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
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

double geometric_passage_probability(const core::ScreenDesign& design, double diameter) {
  if (!(diameter < std::min(design.aperture_x, design.aperture_y))) return 0.0;
  return (design.aperture_x - diameter) * (design.aperture_y - diameter) /
         (design.pitch_x() * design.pitch_y());
}

double passage_time_step(const core::Case& c, double diameter, const PassageProbeOptions& o) {
  const double v = std::max(c.run.max_impact_speed_m_s, impact_speed(c, o));
  const core::TimeStepLimits limits = core::time_step_limits(c.material, diameter, v);
  const double dt = c.run.time_step_s;
  return (dt > 0.0 && dt <= limits.stability) ? dt : limits.recommended;
}

PassageResult run_passage_probe(const core::Case& c, double diameter, const PassageProbeOptions& o) {
  validate(o, diameter);
  const core::ScreenDesign& design = c.design;
  const PerforatedDeck deck(design);
  const double radius = 0.5 * diameter;
  const double g = core::units::kGravity;
  const double dt = passage_time_step(c, diameter, o);

  EngineConfig cfg;
  cfg.pair_law = ContactLaw{};  // identically zero: trials do not interact
  cfg.deck_law = ContactLaw::between(c.material, c.deck_surface);
  cfg.gravity = o.vertical ? Vec3{0.0, 0.0, -g}
                           : Vec3{0.0, g * std::sin(design.incline_rad), -g * std::cos(design.incline_rad)};
  cfg.time_step = dt;
  cfg.skin = c.run.skin;
  cfg.box = {design.width, 0.0};
  cfg.motion = probe_motion(design, o.static_deck);
  cfg.threads = o.threads;
  Engine engine(cfg, deck);

  // Draw every trial before simulating any, three numbers each whatever the mode, so that a seed gives
  // the same positions with and without --static / --vertical.
  std::mt19937_64 rng = stream_for(o.seed, diameter);
  double y_lo = 0, y_hi = 0;
  release_rows(deck, design.pitch_y(), y_lo, y_hi);
  const double period = cfg.motion.period();
  const auto n = static_cast<std::size_t>(o.trials);
  std::vector<PassageTrial> trials(n);
  std::vector<std::int64_t> release_step(n);
  for (std::size_t k = 0; k < n; ++k) {
    trials[k].x = uniform01(rng) * design.width;
    trials[k].y = y_lo + uniform01(rng) * (y_hi - y_lo);
    const double phase_time = uniform01(rng) * period;
    release_step[k] = std::llround(phase_time / dt);
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return release_step[a] < release_step[b]; });

  const auto limit_steps = static_cast<std::int64_t>(std::ceil(o.max_time_s / dt));
  // A resting sphere on a moving deck is not at rest in the deck frame for long, and may still be shaken
  // through: the rest rule is for static decks only.
  const bool deck_static = cfg.motion.amplitude == 0.0;
  const double rest_speed2 = o.rest_speed_m_s * o.rest_speed_m_s;
  const auto rest_steps = static_cast<std::int64_t>(std::ceil(o.rest_time_s / dt));
  std::vector<std::int64_t> rest_since(n, -1);  // step since which the sphere is at rest, or -1
  const double pass_below = -deck.thickness() - radius;
  AttemptTracker tracker;  // the full simulation's attempt definition and gap
  std::vector<AttemptEvent> events;
  std::size_t released = 0, resolved = 0;
  const Vec3 inlet{0.0, 0.0, -c.feed.inlet_speed_m_s};

  while (resolved < n) {
    while (released < n && release_step[order[released]] <= engine.step_count()) {
      const std::size_t k = order[released++];
      const Vec3 s = engine.deck_displacement();
      trials[k].release_time_s = engine.time();
      engine.add({{trials[k].x, trials[k].y + s.y, s.z + c.feed.drop_height + radius},
                  inlet,
                  {},
                  radius,
                  c.material.density_kg_m3,
                  static_cast<std::uint64_t>(k),
                  0});
      release_step[k] = engine.step_count();  // the step it really started at, for the time limit
    }
    if (engine.live_count() == 0) {
      // Nothing in flight until the next release: jump the clock instead of stepping an empty engine.
      const std::int64_t next = release_step[order[released]];
      engine.set_clock(static_cast<double>(next) * dt, next);
      continue;
    }
    engine.step();

    const Particles& p = engine.particles();
    const Vec3 shift = engine.deck_displacement();
    const Vec3 deck_v = engine.deck_velocity();
    const double t = engine.time();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!engine.alive(i)) continue;
      const std::uint64_t id = p.id[i];
      PassageTrial& tr = trials[id];
      if (p.deck_touches[i] > 0) tr.touched_deck = true;
      const Vec3 x = p.x[i] - shift;
      if (x.z < pass_below) {
        tr.outcome = TrialOutcome::kPassed;
        tr.attempts = tracker.passed(t, id, events);
      } else if (x.y > deck.length()) {
        tr.outcome = TrialOutcome::kLeft;
        tr.attempts = tracker.left(id, events);
      } else {
        tracker.observe(t, id, 0, x, p.v[i] - deck_v, radius, deck.hole_at(x.x, x.y), events);
        const std::int32_t a = tracker.attempts(id);
        const bool out_of_attempts = a > o.max_attempts || (a == o.max_attempts && !tracker.in_attempt(id));
        bool at_rest = false;
        if (deck_static && p.deck_touches[i] > 0 && norm2(p.v[i]) < rest_speed2) {
          if (rest_since[id] < 0) rest_since[id] = engine.step_count();
          at_rest = engine.step_count() - rest_since[id] >= rest_steps;
        } else {
          rest_since[id] = -1;
        }
        if (!out_of_attempts && !at_rest && engine.step_count() - release_step[id] < limit_steps) continue;
        tr.outcome = TrialOutcome::kUnresolved;
        tr.attempts = tracker.left(id, events);
      }
      engine.remove(i);  // slots stay valid until the next step's rebuild
      ++resolved;
    }
    events.clear();  // the probe needs only the per-trial counts the tracker returns
  }

  PassageResult r;
  r.diameter = diameter;
  r.trials = o.trials;
  r.time_step_s = dt;
  r.geometric_probability = geometric_passage_probability(design, diameter);
  std::int64_t attempts_sum = 0;
  for (const PassageTrial& tr : trials) {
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
        break;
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
