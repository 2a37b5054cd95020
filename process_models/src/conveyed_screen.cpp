// The conveyed-bed screen model (sift/process_models/conveyed_screen.hpp; docs/models.md, "Operating
// conditions").
#include "sift/process_models/conveyed_screen.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "sift/process_models/conveying.hpp"
#include "sift/process_models/lanes.hpp"
#include "sift/process_models/screen_models.hpp"

namespace sift::process_models {

std::vector<ParameterDescriptor> bed_parameters() {
  const BedParameters d;
  return {
      {"bed_friction", "-", 0.02, 1.0, d.friction,
       "effective friction of the bed in the conveying law at the reference incline of 15 degrees: with "
       "friction_per_tan_incline sets the transport speed",
       false},
      {"attempts_per_impact", "-", 0.01, 20.0, d.attempts_per_impact,
       "attempts per deck impact of a particle in a thin bed: attempts per metre = this x n / v (n the "
       "conveying law's impacts per second, f while thrown once a cycle)",
       true},
      {"crowding_load", "kg/m2", 0.01, 1000.0, d.crowding_load,
       "L_c: bed load (mass per area of deck) at which the attempt rate is halved by crowding", true},
      {"coarse_exclusion", "-", 0.0, 20.0, d.coarse_exclusion,
       "g: a loaded bed keeps the coarse off the deck, rate x exp(-g (d/d_mean - 1) L / (L + L_c))", false},
      {"sliding_attempts", "-", 0.0, 20.0, d.sliding_attempts,
       "attempts per hole crossed while on the plate (the share 1 - phi of the time not in flight) in a thin "
       "bed: attempts per metre = this x (1 - phi) / pitch_y",
       false},
      {"friction_per_tan_incline", "-", 0.0, 3.0, d.friction_per_tan_incline,
       "rise of the conveying law's effective friction with tan(incline): mu = bed_friction + this x "
       "(tan(alpha) - tan(15 deg)), at least 0.01",
       false},
      {"approach_per_incline", "-", 0.0, 2.0, d.approach_per_incline,
       "a landing's approach angle to the deck normal per radian of incline: the hole seen foreshortened "
       "along the flow to a_y cos(theta) - t sin(theta)",
       false},
      {"size_exclusion", "-", 0.0, 10.0, d.size_exclusion,
       "g_0: the coarse attempt less than the fines even in a thin bed, rate x exp(-(g_0 + g L / (L + L_c)) "
       "(d/d_mean - 1))",
       false},
      {"frailty", "-", 0.0, 5.0, d.frailty,
       "c: variance of a particle's own factor on its p per attempt (gamma, mean 1): the class's survival "
       "(1 + c H)^(-1/c) of its cumulative hazard H, exp(-H) at c = 0",
       false},
      {"impact_exponent", "-", -1.0, 2.0, d.impact_exponent,
       "e: a landing's p times (u / 0.3 m/s)^-e, u the conveying law's closing speed at landing (a hard "
       "landing rebounds before it finds the hole)",
       false},
      {"pressing_load", "kg/m2", 0.1, 1000.0, d.pressing_load,
       "L_p: under a bed of load L the law's exponent is k e^(-L / L_p) (the bed's weight presses its "
       "near-mesh particles through)",
       true}};
}

double impact_factor(const ConveyingPath& path, const BedParameters& bed) {
  constexpr double kReferenceSpeed = 0.3;  // m/s
  // A landing slower than 1 mm/s is taken at 1 mm/s: the factor stays finite at a throw number of 1.
  constexpr double kSlowest = 1e-3;
  if (path.impacts_per_s <= 0 || bed.impact_exponent == 0) return 1.0;
  return std::pow(std::max(path.impact_speed_m_s, kSlowest) / kReferenceSpeed, -bed.impact_exponent);
}

core::ScreenDesign landing_view(const core::ScreenDesign& design, const BedParameters& bed) {
  const double theta = bed.approach_per_incline * std::abs(design.incline_rad);
  core::ScreenDesign seen = design;
  const double pitch = design.pitch_y() * std::cos(theta);
  seen.aperture_y = std::max(0.0, design.aperture_y * std::cos(theta) - design.thickness * std::sin(theta));
  seen.bar_y = pitch - seen.aperture_y;
  return seen;
}

double effective_friction(const core::ScreenDesign& design, const BedParameters& bed) {
  // Centred on the reference incline, where most calibration designs sit: the two parameters are then
  // nearly independent (a level-deck friction and a slope trade off against each other along the fit).
  const double reference = std::tan(15.0 * std::numbers::pi / 180.0);
  return std::max(0.01,
                  bed.friction + bed.friction_per_tan_incline * (std::tan(design.incline_rad) - reference));
}

namespace {
// Sub-steps of the march per deck segment, each by the midpoint rule: the passings differ by at most
// 0.1 % points from 64 sub-steps on the base case and the operating-space cases op01 and op13 (checked
// when this was chosen; the DEM's intervals are 1-3 % points wide).
constexpr int kSubSteps = 4;
// The slowest bed speed the march uses (m/s): a stalled bed (the conveying law never reaches a position)
// still has a finite, crowded attempt rate (lambda -> kappa f L_c / q as v -> 0).
constexpr double kMinSpeed = 1e-4;
}  // namespace

AttemptRates thin_bed_attempt_rates(const core::ScreenDesign& design, const BedParameters& bed, double v,
                                    const ConveyingPath& path) {
  // Holes crossed per metre: the time on the plate, 1 - phi, over the pitch. The law's slip on the plate
  // (ConveyingPath::slip_speed_m_s) would count no crossing for a particle stuck to the plate, but fitted
  // in its place it predicted the DEM's passings worse held out (docs/models.md, "Operating conditions"),
  // and the DEM's crossings are far fewer than either gives (docs/study-operating-space.md).
  return {bed.attempts_per_impact * path.impacts_per_s / v,
          bed.sliding_attempts * (1.0 - path.flight_fraction) / design.pitch_y()};
}

ConveyingPath deck_path(const core::ScreenDesign& design, const BedParameters& bed) {
  const std::array<double, 1> end{design.length};
  return convey(design, effective_friction(design, bed), end);
}

double mean_attempt_probability(const core::ScreenDesign& design, const BedParameters& bed,
                                const ConveyingPath& path, double p_landing, double p_sliding) {
  const double t = path.arrival_time_s[0];
  const double v = std::max(std::isfinite(t) && t > 0 ? design.length / t : kMinSpeed, kMinSpeed);
  const AttemptRates r = thin_bed_attempt_rates(design, bed, v, path);
  const double total = r.landing + r.sliding;
  return total > 0 ? (r.landing * p_landing + r.sliding * p_sliding) / total : p_sliding;
}

MarchPath march_path(const core::ScreenDesign& design, const core::Feed& feed, const BedParameters& bed,
                     int segments) {
  check_model_input(design, feed, segments);
  const auto grid = deck_grid(design, feed, segments);
  const std::size_t nb = grid.travelled.size();
  // The march's positions: kSubSteps between neighbouring boundaries.
  MarchPath m;
  m.at.reserve((nb - 1) * kSubSteps + 1);
  m.at.push_back(grid.travelled[0]);
  for (std::size_t k = 0; k + 1 < nb; ++k)
    for (int j = 1; j <= kSubSteps; ++j)
      m.at.push_back(grid.travelled[k] + (grid.travelled[k + 1] - grid.travelled[k]) * j / kSubSteps);
  m.path = convey(design, effective_friction(design, bed), m.at);
  return m;
}

ConveyedBed conveyed_bed(const core::ScreenDesign& design, const core::Feed& feed,
                         const AttemptProbabilities& p, const BedParameters& bed, int segments) {
  return conveyed_bed(design, feed, p, bed, segments, march_path(design, feed, bed, segments));
}

ConveyedBed conveyed_bed(const core::ScreenDesign& design, const core::Feed& feed,
                         const AttemptProbabilities& p, const BedParameters& bed, int segments,
                         const MarchPath& march) {
  const ProbabilitiesAtLoad constant = [&p](double, AttemptProbabilities& out) { out = p; };
  return conveyed_bed(design, feed, constant, bed, segments, march);
}

double pressing_factor(double load_kg_m2, const BedParameters& bed) {
  return std::exp(-std::max(load_kg_m2, 0.0) / bed.pressing_load);
}

ConveyedBed conveyed_bed(const core::ScreenDesign& design, const core::Feed& feed,
                         const ProbabilitiesAtLoad& p_at, const BedParameters& bed, int segments,
                         const MarchPath& march) {
  check_model_input(design, feed, segments);
  const std::size_t nc = feed.classes.size();
  const auto grid = deck_grid(design, feed, segments);
  const std::size_t nb = grid.travelled.size();
  const std::vector<double>& at = march.at;
  const ConveyingPath& path = march.path;

  // survival[i]: the fraction of class i still on the deck; the load is the feed rate times what is left
  // (a feed without a rate is a trickle: no load).
  // With a frailty variance c > 0 each particle's p per attempt is scaled by its own a ~ Gamma(mean 1,
  // variance c) (the DEM's life tables: the hazard falls with the attempt number), so the class's survival
  // is E[exp(-a H)] = (1 + c H)^(-1/c) of its cumulative hazard H per unit a (frailty_survival).
  std::vector<double> survival(nc, 1.0), cumulative_hazard(nc, 0.0);
  auto survival_of = [&bed](double h) { return frailty_survival(h, bed.frailty, 1.0); };
  auto unit_hazard = [](double pk) { return -std::log1p(-std::min(pk, 1.0 - 1e-12)); };  // -ln(1 - p)
  AttemptProbabilities p;  // at the current step's load
  ConveyedBed out;
  out.travelled = grid.travelled;
  out.speed_m_s.assign(nb, std::numeric_limits<double>::quiet_NaN());
  out.load_kg_m2.assign(nb, std::numeric_limits<double>::quiet_NaN());
  out.attempts_per_m.assign(nc, std::vector<double>(nb, 0.0));
  out.cumulative.assign(nc * nb, 0.0);
  // lambda: attempts per metre (both kinds; of which landings lambda_landing), hazard: the passing hazard
  // per metre, per class.
  std::vector<double> lambda(nc), lambda_landing(nc), hazard(nc);
  auto rates = [&](double v) {  // the attempt rates at the bed's current state and speed v
    double left = 0, md = 0;
    for (std::size_t i = 0; i < nc; ++i) {
      const double w = feed.classes[i].mass_fraction * survival[i];
      left += w;
      md += w * feed.classes[i].diameter;
    }
    const double d_mean = left > 0 ? md / left : 0.0;
    const double load = feed.mass_rate_kg_s * left / design.width / v;
    const AttemptRates free = thin_bed_attempt_rates(design, bed, v, path);
    const double crowd = 1.0 / (1.0 + load / bed.crowding_load);
    const double depth_weight = load / (load + bed.crowding_load);
    p_at(load, p);
    for (std::size_t i = 0; i < nc; ++i) {
      const double rel = d_mean > 0 ? feed.classes[i].diameter / d_mean - 1.0 : 0.0;
      const double cut = crowd * std::exp(-(bed.size_exclusion + bed.coarse_exclusion * depth_weight) * rel);
      lambda[i] = (free.landing + free.sliding) * cut;
      lambda_landing[i] = free.landing * cut;
      hazard[i] = (free.landing * unit_hazard(p.landing[i]) + free.sliding * unit_hazard(p.sliding[i])) * cut;
    }
    return load;
  };
  // The bed at boundary b is recorded as the sub-step starting there sees it (the last boundary: as the
  // sub-step ending there left it). Boundaries upstream of the feed point hold no bed (NaN, nothing passed).
  auto record = [&](std::size_t b, double v, double load) {
    out.speed_m_s[b] = v;
    out.load_kg_m2[b] = load;
    for (std::size_t i = 0; i < nc; ++i) {
      out.attempts_per_m[i][b] = lambda[i];
      out.cumulative[i * nb + b] = std::clamp(1.0 - survival[i], 0.0, 1.0);
    }
  };
  double v = 0;
  std::vector<double> start(nc), attempts_sum(nc, 0.0), landings_sum(nc, 0.0), travel_sum(nc, 0.0);
  // Each kind's passes along the deck, for its p per attempt as a DEM run measures it (passes over
  // attempts): the step's p times its attempts, times the survivors' mean frailty factor E[a S_a] / E[S_a]
  // = 1 / (1 + c H) (to first order in p).
  std::vector<double> landing_passes(nc, 0.0), crossing_passes(nc, 0.0);
  for (std::size_t s = 0; s + 1 < at.size(); ++s) {
    const double dy = at[s + 1] - at[s];
    if (dy <= 0) continue;
    const double dt = path.arrival_time_s[s + 1] - path.arrival_time_s[s];
    v = std::max(std::isfinite(dt) && dt > 0 ? dy / dt : kMinSpeed, kMinSpeed);
    const double load = rates(v);
    if (s % kSubSteps == 0) record(s / kSubSteps, v, load);
    // Midpoint rule: the step takes the rates of the bed its first half leaves (second order in the
    // step, where the load falls fast near the feed).
    start = cumulative_hazard;
    for (std::size_t i = 0; i < nc; ++i) survival[i] = survival_of(start[i] + 0.5 * hazard[i] * dy);
    rates(v);
    for (std::size_t i = 0; i < nc; ++i) {  // at the midpoint, as the step's rates
      attempts_sum[i] += lambda[i] * survival[i] * dy;
      landings_sum[i] += lambda_landing[i] * survival[i] * dy;
      travel_sum[i] += survival[i] * dy;
      // E[a exp(-a H)] = S / (1 + c H) for the gamma frailty
      const double w = survival[i] / (1.0 + bed.frailty * (start[i] + 0.5 * hazard[i] * dy)) * dy;
      landing_passes[i] += lambda_landing[i] * p.landing[i] * w;
      crossing_passes[i] += (lambda[i] - lambda_landing[i]) * p.sliding[i] * w;
    }
    for (std::size_t i = 0; i < nc; ++i) {
      cumulative_hazard[i] = start[i] + hazard[i] * dy;
      survival[i] = survival_of(cumulative_hazard[i]);
    }
  }
  if (v > 0) record(nb - 1, v, rates(v));
  out.mean_attempts_per_m.resize(nc);
  out.mean_landings_per_m.resize(nc);
  out.mean_crossings_per_m.resize(nc);
  out.mean_p_landing.resize(nc);
  out.mean_p_crossing.resize(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    const double travel = travel_sum[i] > 0 ? travel_sum[i] : std::numeric_limits<double>::quiet_NaN();
    out.mean_attempts_per_m[i] = attempts_sum[i] / travel;
    out.mean_landings_per_m[i] = landings_sum[i] / travel;
    out.mean_crossings_per_m[i] = (attempts_sum[i] - landings_sum[i]) / travel;
    const double landings = landings_sum[i], crossings = attempts_sum[i] - landings_sum[i];
    out.mean_p_landing[i] = landings > 0 ? landing_passes[i] / landings : p.landing[i];
    out.mean_p_crossing[i] = crossings > 0 ? crossing_passes[i] / crossings : p.sliding[i];
  }
  return out;
}

core::PassingResult conveyed_result(const core::ScreenDesign& design, const core::Feed& feed, int segments,
                                    const ConveyedBed& bed) {
  return assemble_result(design, feed, segments, bed.cumulative);
}

}  // namespace sift::process_models
