// Conveying of a point mass by an inclined vibrating deck (sift/process_models/conveying.hpp).
#include "sift/process_models/conveying.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "sift/core/units.hpp"

namespace sift::process_models {

double normal_throw_number(const core::ScreenDesign& s) {
  const double w = 2.0 * std::numbers::pi * s.frequency_hz;
  return s.amplitude * w * w * std::sin(s.vibration_angle_rad) /
         (core::units::kGravity * std::cos(s.incline_rad));
}

ConveyingPath convey(const core::ScreenDesign& s, double friction, std::span<const double> distances,
                     double max_time_s) {
  ConveyingPath out;
  out.arrival_time_s.assign(distances.size(), std::numeric_limits<double>::infinity());
  if (distances.empty()) return out;
  const double g = core::units::kGravity;
  const double gy = g * std::sin(s.incline_rad), gz = -g * std::cos(s.incline_rad);
  const double w = 2.0 * std::numbers::pi * s.frequency_hz;
  const double ay_amp = s.amplitude * std::cos(s.vibration_angle_rad);  // stroke along the deck
  const double az_amp = s.amplitude * std::sin(s.vibration_angle_rad);  // and normal to it
  // 128 steps a cycle: the arrival times converge to within 1 % (checked against 1,024 in the tests).
  constexpr int kStepsPerCycle = 128;
  const double dt = s.frequency_hz > 0 ? 1.0 / (s.frequency_hz * kStepsPerCycle) : 1e-3;
  double t = 0, y = 0, vy = 0, z = 0, vz = az_amp * w;  // at rest along the deck, riding the plate
  bool contact = true;
  double flight_time = 0;
  std::size_t next = 0;
  while (next < distances.size() && distances[next] <= 0) out.arrival_time_s[next++] = 0;
  // Once the motion repeats from cycle to cycle (the same speed at the same phase, three cycles running)
  // it advances by the same distance each cycle: the remaining arrivals are extrapolated (within the
  // stroke's sub-cycle swing, A cos(beta), of the stepped ones), and a mass that repeats without advancing
  // is stalled for good. A bed accelerating down a steep deck never repeats and is stepped to the end.
  // The stroke's phase after i steps is 2 pi i / kStepsPerCycle whatever the design: its sines and
  // cosines are one table for every call (a still deck, f = 0, has phase 0 throughout).
  static const auto table = [] {
    std::array<std::array<double, kStepsPerCycle + 1>, 2> t{};
    for (int k = 0; k <= kStepsPerCycle; ++k) {
      t[0][static_cast<std::size_t>(k)] = std::sin(2.0 * std::numbers::pi * k / kStepsPerCycle);
      t[1][static_cast<std::size_t>(k)] = std::cos(2.0 * std::numbers::pi * k / kStepsPerCycle);
    }
    return t;
  }();
  static const std::array<double, kStepsPerCycle + 1> still_sin{}, still_cos = [] {
    std::array<double, kStepsPerCycle + 1> c{};
    c.fill(1.0);
    return c;
  }();
  const auto& sin_at = s.frequency_hz > 0 ? table[0] : still_sin;
  const auto& cos_at = s.frequency_hz > 0 ? table[1] : still_cos;
  std::size_t phase = 0;  // steps into the current cycle
  int step_in_cycle = 0, repeats = 0;
  double y_cycle = 0, vy_cycle = vy;
  bool periodic = false;
  // Landings counted at the last cycle boundaries (newest last): the impact rate over the last whole cycles.
  constexpr std::size_t kRateCycles = 4;
  std::array<long, kRateCycles + 1> landings_at{};
  std::array<double, kRateCycles + 1> flight_at{};        // and the time in flight
  std::array<double, kRateCycles + 1> angle_at{};         // and the sum of the landings' approach angles
  std::array<double, kRateCycles + 1> closing_at{};       // and of their closing speeds
  std::array<double, kRateCycles + 1> slip_at{}, y_at{};  // and the slip on the plate, and the position
  double angle_sum = 0, closing_sum = 0, slip = 0;
  long landings = 0, cycles = 0;
  // A landing counts as an impact when its flight lasted at least 1/32 of a cycle (a guard against a
  // flight of a step or two; the shortest flights of a thrown bed are longer, a tenth of a cycle at a
  // normal throw number of 1.05).
  constexpr int kImpactFlightSteps = kStepsPerCycle / 32;
  int flight_steps = 0;
  while (next < distances.size() && t < max_time_s) {
    if (++step_in_cycle == kStepsPerCycle) {
      step_in_cycle = 0;
      repeats = std::abs(vy - vy_cycle) < 1e-6 ? repeats + 1 : 0;
      if (repeats >= 3 && s.frequency_hz > 0) {
        periodic = true;
        break;
      }
      y_cycle = y;
      vy_cycle = vy;
      std::rotate(landings_at.begin(), landings_at.begin() + 1, landings_at.end());
      landings_at.back() = landings;
      std::rotate(flight_at.begin(), flight_at.begin() + 1, flight_at.end());
      flight_at.back() = flight_time;
      std::rotate(angle_at.begin(), angle_at.begin() + 1, angle_at.end());
      angle_at.back() = angle_sum;
      std::rotate(closing_at.begin(), closing_at.begin() + 1, closing_at.end());
      closing_at.back() = closing_sum;
      std::rotate(slip_at.begin(), slip_at.begin() + 1, slip_at.end());
      slip_at.back() = slip;
      std::rotate(y_at.begin(), y_at.begin() + 1, y_at.end());
      y_at.back() = y;
      ++cycles;
    }
    const double sn = sin_at[phase], cs = cos_at[phase];
    const double sn_next = sin_at[phase + 1], cs_next = cos_at[phase + 1];
    phase = phase + 1 == kStepsPerCycle ? 0 : phase + 1;
    const double vyp = ay_amp * w * cs, ayp = -ay_amp * w * w * sn, azp = -az_amp * w * w * sn;
    const double normal = azp - gz;  // the plate's push per unit mass needed to keep the mass on it
    const double y_before = y;
    if (contact && normal > 0) {
      const double u = vy - vyp, need = ayp - gy;
      if (std::abs(u) < 1e-9 && std::abs(need) <= friction * normal) {
        vy += ayp * dt;  // sticks: moves with the plate
      } else {
        const double sign = (std::abs(u) > 1e-9 ? u : -need) > 0 ? 1.0 : -1.0;
        const double accel = gy - friction * normal * sign;
        // Sliding until the relative speed would change sign: it sticks there.
        const bool sticks = std::abs(u) > 1e-9 && (u + (accel - ayp) * dt) * u < 0;
        const double vy_end = sticks ? vyp + ayp * dt : vy + accel * dt;
        // The slip over the step: the relative speed falls linearly from u to its end value (0 where the
        // mass sticks within the step: the trapezoid then over-counts by at most one step's slip).
        const double u_end = sticks ? 0.0 : vy_end - (vyp + ayp * dt);
        slip += 0.5 * (std::abs(u) + std::abs(u_end)) * dt;
        vy = vy_end;
      }
      y += vy * dt;
      t += dt;
      z = az_amp * sn_next;
      vz = az_amp * w * cs_next;
    } else {
      if (contact) flight_steps = 0;  // take-off
      ++flight_steps;
      contact = false;
      vy += gy * dt;
      vz += gz * dt;
      y += vy * dt;
      z += vz * dt;
      t += dt;
      flight_time += dt;
      const double zp = az_amp * sn_next, vzp = az_amp * w * cs_next;
      // Just after take-off the stepped mass can dip below the exact plate while still moving up faster
      // than it (the step's error, not a landing: the plate falls away faster than g): it is put back on
      // the plate's surface and flies on. A landing meets the plate at a closing speed.
      if (z <= zp && vzp <= vz) {
        z = zp;
      } else if (z <= zp) {  // lands: the normal velocity is lost, the slip is cut by at most mu times that
                             // impulse
        const double jn = vzp - vz;
        const double u = vy - ay_amp * w * cs_next;
        const double cut = std::min(std::abs(u), friction * jn);
        vy -= u > 0 ? cut : -cut;
        z = zp;
        vz = vzp;
        contact = true;
        if (flight_steps >= kImpactFlightSteps) {
          ++landings;
          angle_sum += std::atan2(std::abs(u), jn);  // to the deck normal, in the flow plane
          closing_sum += jn;
        }
      }
    }
    while (next < distances.size() && y >= distances[next]) {
      // linear in the step
      const double f = y > y_before ? (distances[next] - y_before) / (y - y_before) : 1.0;
      out.arrival_time_s[next++] = t - dt + f * dt;
    }
  }
  if (periodic) {
    const double period = 1.0 / s.frequency_hz, advance = y - y_cycle;  // over the last whole cycle
    if (advance > 1e-9)
      for (; next < distances.size(); ++next)
        out.arrival_time_s[next] = t + (distances[next] - y) / advance * period;
  }
  out.flight_fraction = t > 0 ? flight_time / t : 0.0;
  if (s.frequency_hz > 0 && cycles > 0) {
    // Over the last whole cycles, up to kRateCycles (fewer when the march ended sooner): the periodic
    // motion's share, free of the release transient and of where the march happened to stop (which
    // would make both jump as a parameter moves the stop by a cycle).
    const long n = std::min<long>(cycles, static_cast<long>(kRateCycles));
    const std::size_t first = kRateCycles - static_cast<std::size_t>(n);
    const double span = static_cast<double>(n) / s.frequency_hz;
    out.impacts_per_s = static_cast<double>(landings_at.back() - landings_at[first]) / span;
    // (clamped: the steps of a mass in flight all cycle long sum to the span only to rounding)
    out.flight_fraction = std::clamp((flight_at.back() - flight_at[first]) / span, 0.0, 1.0);
    const long landed = landings_at.back() - landings_at[first];
    if (landed > 0) {
      out.landing_angle_rad = (angle_at.back() - angle_at[first]) / static_cast<double>(landed);
      out.impact_speed_m_s = (closing_at.back() - closing_at[first]) / static_cast<double>(landed);
    }
    out.slip_speed_m_s = (slip_at.back() - slip_at[first]) / span;
    out.cycle_speed_m_s = (y_at.back() - y_at[first]) / span;
  } else if (t > 0) {
    // a still deck (or a march shorter than a cycle): over the whole march
    out.slip_speed_m_s = slip / t;
    out.cycle_speed_m_s = y / t;
  }
  return out;
}

}  // namespace sift::process_models
