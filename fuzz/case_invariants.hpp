#pragma once
// What every accepted case must satisfy (io/src/case.cpp's ranges, in SI): sizes positive and finite, the
// feed a distribution on the deck, a time step the engine can take. Shared by the case, study, goal and
// space harnesses (each of those loads cases).
#include <cmath>
#include <numbers>
#include <string>

#include "fuzz_common.hpp"
#include "sift/core/case.hpp"
#include "sift/core/contact_time.hpp"

namespace sift::fuzz {

inline void check_design(const core::ScreenDesign& d, const std::string& where) {
  require(finite_positive(d.aperture_x) && finite_positive(d.aperture_y), where + ": aperture not > 0");
  require(finite_non_negative(d.bar_x) && finite_non_negative(d.bar_y), where + ": bar not >= 0");
  require(finite_positive(d.pitch_x()) && finite_positive(d.pitch_y()), where + ": pitch not > 0");
  require(finite_positive(d.length), where + ": length not > 0");
  require(finite_positive(d.width), where + ": width not > 0");
  require(finite_positive(d.thickness), where + ": thickness not > 0");
  require(std::isfinite(d.incline_rad) && std::abs(d.incline_rad) <= std::numbers::pi / 4 * (1 + 1e-12),
          where + ": incline outside [-45, 45] deg");
  require(finite_non_negative(d.amplitude), where + ": amplitude not >= 0");
  require(finite_non_negative(d.frequency_hz), where + ": frequency not >= 0");
  require(std::isfinite(d.vibration_angle_rad) && d.vibration_angle_rad >= 0 &&
              d.vibration_angle_rad <= std::numbers::pi * (1 + 1e-12),
          where + ": vibration angle outside [0, 180] deg");
  const double open = d.open_area();
  require(std::isfinite(open) && open > 0 && open <= 1, where + ": open area outside (0, 1]");
}

/// `steady_within_run`: a case file's steady window starts before its end time; a run file's need not (a
/// short window of a case, `sift simulate --end-time` before its steady_from_s, is a valid run analysed
/// with --steady-from: docs/run-file.md), so the run-file harness checks only that it is finite and >= 0.
inline void check_case(const core::Case& c, const std::string& where = "case",
                       bool steady_within_run = true) {
  const auto& d = c.design;
  check_design(d, where);
  require(d.bar_x > 0 && d.bar_y > 0, where + ": a case's bars must be > 0");
  // X is periodic: a whole number of pitches, at least one.
  const double n = d.width / d.pitch_x();
  require(std::isfinite(n) && n >= 1 - 1e-6 && std::abs(n - std::round(n)) <= 1e-6 * std::round(n),
          where + ": width not a whole number of pitches");

  const auto& m = c.material;
  require(finite_positive(m.density_kg_m3), where + ": density not > 0");
  require(finite_positive(m.young_pa), where + ": Young's modulus not > 0");
  require(std::isfinite(m.poisson) && m.poisson >= 0 && m.poisson < 0.5,
          where + ": poisson outside [0, 0.5)");
  for (const auto* s : {&m.surface, &c.deck_surface}) {
    require(finite_non_negative(s->sliding_friction) && finite_non_negative(s->rolling_friction) &&
                finite_non_negative(s->damping_s),
            where + ": friction or damping not finite >= 0");
  }

  const auto& f = c.feed;
  require(!f.classes.empty(), where + ": no feed classes");
  double sum = 0, previous = 0;
  for (const auto& k : f.classes) {
    require(finite_positive(k.diameter), where + ": a feed diameter not > 0 (in m)");
    require(k.diameter > previous, where + ": feed diameters not increasing (in m)");
    previous = k.diameter;
    require(std::isfinite(k.mass_fraction) && k.mass_fraction >= 0 && k.mass_fraction <= 1,
            where + ": a mass fraction outside [0, 1]");
    sum += k.mass_fraction;
  }
  require(std::abs(sum - 1) <= 1e-6, where + ": mass fractions do not sum to 1");
  require(finite_non_negative(f.mass_rate_kg_s), where + ": feed rate not >= 0");
  require(finite_non_negative(f.zone_start) && finite_positive(f.zone_length),
          where + ": feed zone not sized");
  require(f.zone_start + f.zone_length <= d.length * (1 + 1e-9), where + ": feed zone off the deck");
  require(finite_non_negative(f.drop_height) && finite_non_negative(f.inlet_speed_m_s),
          where + ": drop height or inlet speed not >= 0");

  const auto& r = c.run;
  require(finite_positive(r.end_time_s), where + ": end time not > 0");
  require(std::isfinite(r.steady_from_s) && r.steady_from_s >= 0 &&
              (!steady_within_run || r.steady_from_s < r.end_time_s),
          where + ": steady window outside [0, end_time)");
  require(finite_positive(r.snapshot_every_s) && finite_positive(r.checkpoint_every_s),
          where + ": snapshot or checkpoint interval not > 0");
  require(finite_positive(r.max_impact_speed_m_s), where + ": max impact speed not > 0");
  require(finite_positive(r.skin), where + ": skin not > 0");
  require(r.segments >= 1 && r.segments <= 10000, where + ": segments outside [1, 10000]");
  // The time step: set (explicitly or automatically), positive, finite and within the stability limit.
  require(finite_positive(r.time_step_s), where + ": time step not finite > 0");
  const auto limits = core::time_step_limits(m, core::smallest_diameter(f), r.max_impact_speed_m_s);
  require(finite_positive(limits.stability) && finite_positive(limits.recommended),
          where + ": time-step limits not finite > 0");
  require(r.time_step_s <= limits.stability * (1 + 1e-12), where + ": time step above the stability limit");
}

}  // namespace sift::fuzz
