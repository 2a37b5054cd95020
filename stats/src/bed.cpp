// The bed per deck segment over the steady window (sift/stats/bed.hpp; docs/physics.md, "Bed quantities").
#include "sift/stats/bed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "sift/core/errors.hpp"

namespace sift::core {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

BedAccumulator::BedAccumulator(const ScreenDesign& design, const Material& material, int segments,
                               std::size_t classes)
    : design_(design), material_(material), segments_(segments), classes_(classes) {
  if (segments < 1) throw InputError("run.segments", std::to_string(segments), ">= 1");
  if (!(design.length > 0)) throw InputError("deck.length", std::to_string(design.length), "> 0");
  if (!(design.width > 0)) throw InputError("deck.width", std::to_string(design.width), "> 0");
  if (!(material.density_kg_m3 > 0))
    throw InputError("material.density_kg_m3", std::to_string(material.density_kg_m3), "> 0");
  const auto n = static_cast<std::size_t>(segments);
  mass_.assign(n, 0.0);
  mass_height_.assign(n, 0.0);
  mass_diameter_.assign(n, 0.0);
}

std::size_t BedAccumulator::segment(double y) const {
  // Positions outside the deck (an event at the discharge end, y = L) go to the nearest segment.
  const double k = std::floor(y / (design_.length / segments_));
  return static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(segments_ - 1)));
}

void BedAccumulator::add(const SnapshotFrame& f) {
  const double w = 2.0 * std::numbers::pi * design_.frequency_hz;
  const double deck_top = design_.amplitude * std::sin(design_.vibration_angle_rad) * std::sin(w * f.time_s);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3& x = f.position[i];
    const double h = x.z - deck_top;
    if (!(x.y >= 0 && x.y < design_.length) || !(h > -design_.thickness)) continue;
    const std::size_t k = segment(x.y);
    const double d = f.diameter[i];
    const double m = material_.sphere_mass(d);
    mass_[k] += m;
    mass_height_[k] += m * std::max(h, 0.0);
    mass_diameter_[k] += m * d;
  }
  ++frames_;
}

BedProfile BedAccumulator::finish(std::span<const AttemptEvent> attempts,
                                  std::span<const OutflowEvent> outflow, std::span<const FeedEvent> feed,
                                  double t0, double t1) const {
  const auto ns = static_cast<std::size_t>(segments_);
  const double seg = design_.length / segments_;
  auto in_window = [&](double t) { return t >= t0 && t <= t1; };
  // Mass and particle counts entering (fed) and leaving through the deck (undersize) per segment, so that
  // the flow through a position is what was fed upstream of it less what passed upstream of it.
  std::vector<double> fed_mass(ns, 0), passed_mass(ns, 0);
  using PerClassSegment = std::vector<std::vector<double>>;  // [class][segment]
  const PerClassSegment zeros(classes_, std::vector<double>(ns, 0));
  PerClassSegment fed_n = zeros, passed_n = zeros, tried = zeros, closed = zeros, passes = zeros;
  auto cls = [&](std::int32_t c) {
    if (c < 0 || static_cast<std::size_t>(c) >= classes_)
      throw InputError("size_class", std::to_string(c), "[0, " + std::to_string(classes_) + ")");
    return static_cast<std::size_t>(c);
  };
  for (const auto& e : feed) {
    if (!in_window(e.time_s)) continue;
    const auto k = segment(e.y);
    fed_mass[k] += e.mass_kg;
    fed_n[cls(e.size_class)][k] += 1;
  }
  for (const auto& e : outflow) {
    if (!in_window(e.time_s) || e.kind != OutflowKind::kUndersize) continue;
    const auto k = segment(e.y);
    passed_mass[k] += e.mass_kg;
    passed_n[cls(e.size_class)][k] += 1;
  }
  for (const auto& e : attempts) {
    if (!in_window(e.time_s)) continue;
    const auto c = cls(e.size_class);
    const auto k = segment(e.y);
    tried[c][k] += 1;
    // An attempt still open at the end has no outcome yet: it counts for the rate, not for p.
    if (e.outcome == AttemptOutcome::kOpen) continue;
    closed[c][k] += 1;
    if (e.outcome == AttemptOutcome::kPass) passes[c][k] += 1;
  }

  BedProfile b;
  b.frames = frames_;
  const double window = t1 - t0;
  // Flow through a segment's centre: all fed and passed upstream of the segment, half of its own (the
  // events inside a segment are taken as spread evenly along it).
  b.mass_flow_kg_s.resize(ns);
  double up = 0;
  for (std::size_t k = 0; k < ns; ++k) {
    const double own = fed_mass[k] - passed_mass[k];
    b.mass_flow_kg_s[k] = window > 0 ? std::max(0.0, up + 0.5 * own) / window : kNaN;
    up += own;
  }
  b.attempts_per_m.assign(classes_, std::vector<double>(ns, kNaN));
  for (std::size_t c = 0; c < classes_; ++c) {
    double n_in = 0;  // particles of the class crossing the segment's upstream boundary in the window
    for (std::size_t k = 0; k < ns; ++k) {
      const double n_out = n_in + fed_n[c][k] - passed_n[c][k];
      // Distance travelled in the segment: the mean of the counts through its two ends times its length
      // (whole for those crossing it, half on average for one fed or passing inside it).
      const double travelled = 0.5 * (n_in + std::max(n_out, 0.0)) * seg;
      if (travelled > 0) b.attempts_per_m[c][k] = tried[c][k] / travelled;
      n_in = std::max(n_out, 0.0);
    }
  }
  b.p_per_attempt.assign(classes_, std::vector<double>(ns, kNaN));
  for (std::size_t c = 0; c < classes_; ++c)
    for (std::size_t k = 0; k < ns; ++k)
      if (closed[c][k] > 0) b.p_per_attempt[c][k] = passes[c][k] / closed[c][k];
  b.closed_attempts = closed;
  if (frames_ == 0) return b;
  const double area = seg * design_.width;
  b.holdup_kg_m2.resize(ns);
  b.depth_m.resize(ns);
  b.mean_diameter_m.resize(ns);
  b.transport_speed_m_s.resize(ns);
  double flow_sum = 0, holdup_per_m_sum = 0, depth_sum = 0, holdup_sum = 0;
  int bed_segments = 0;
  for (std::size_t k = 0; k < ns; ++k) {
    const double m = mass_[k] / frames_;
    b.holdup_kg_m2[k] = m / area;
    b.depth_m[k] = mass_[k] > 0 ? 2.0 * mass_height_[k] / mass_[k] : kNaN;
    b.mean_diameter_m[k] = mass_[k] > 0 ? mass_diameter_[k] / mass_[k] : kNaN;
    const double per_m = m / seg;
    b.transport_speed_m_s[k] = per_m > 0 ? b.mass_flow_kg_s[k] / per_m : kNaN;
    if (mass_[k] > 0) {
      flow_sum += b.mass_flow_kg_s[k];
      holdup_per_m_sum += per_m;
      depth_sum += b.depth_m[k];
      holdup_sum += b.holdup_kg_m2[k];
      ++bed_segments;
    }
  }
  if (bed_segments > 0) {
    b.mean_depth_m = depth_sum / bed_segments;
    b.transport_speed_m_s_mean = holdup_per_m_sum > 0 ? flow_sum / holdup_per_m_sum : kNaN;
    b.bulk_density_kg_m3 = depth_sum > 0 ? holdup_sum / depth_sum : kNaN;
  }
  return b;
}

}  // namespace sift::core
