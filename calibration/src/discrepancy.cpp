#include "sift/calibration/discrepancy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "sift/calibration/domain.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/core/errors.hpp"
#include "sift/process_models/partition.hpp"

namespace sift::calibration {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// As bands.cpp: a fraction within 1e-12 of 0 or 1 is structural (cannot pass, passes whole).
constexpr double kEdge = 1e-12;
// Counts on either side of a class's passing for its cll to enter the discrepancy's likelihood.
constexpr double kCounts = 5;

// The complementary log-log link: cll(P) = ln(-ln(1 - P)). For every Whiten & White model,
// P = 1 - (1 - p)^n, so cll(P) = ln n + ln(-ln(1 - p)), and for the kinetic ones P = 1 - exp(-k t),
// cll(P) = ln(k t): an error in the number of attempts (or the rate) by a factor is one shift on this
// scale, whatever the class. Near 0 it is ln P, as the logit; near 1 it grows like ln(-ln(1 - P)), not
// like -ln(1 - P), so a class that passes almost whole is not charged a large error for a small one.
double cll(double f) {
  return std::log(-std::log1p(-f));
}
double cll_inverse(double x) {
  return -std::expm1(-std::exp(x));
}
/// Counting variance of cll of a binomial proportion f of n (delta method): f / (n (1 - f) ln^2(1 - f)).
double cll_variance(double f, double n) {
  const double l = std::log1p(-f);
  return f / (n * (1 - f) * l * l);
}

/// Negative log-likelihood (up to a constant) of the points under sigma(dist)^2 = s0^2 + (s1 dist)^2.
double nll(std::span<const DiscrepancyPoint> pts, double s0, double s1) {
  double s = 0;
  for (const auto& p : pts) {
    const double v = s0 * s0 + s1 * s1 * p.distance * p.distance + p.noise_variance;
    s += std::log(v) + p.residual * p.residual / v;
  }
  return s;
}

/// Partition summary from a per-class comparison, observed or predicted (partition to oversize = 1 - P).
process_models::PartitionSummary summary_of(const std::vector<ClassComparison>& cc, bool observed) {
  std::vector<double> d, e;
  for (const auto& c : cc) {
    d.push_back(c.diameter);
    e.push_back(1.0 - (observed ? c.observed_percent : c.predicted_percent) / 100.0);
  }
  return process_models::summarize_partition(d, e);
}

json scale_json(const DiscrepancyScale& s, const char* scale) {
  auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  return {{"scale", scale},
          {"available", s.available},
          {"s0", num(s.s0)},
          {"s1", num(s.s1)},
          // l = s0 / s1: the distance at which the discrepancy has grown by sqrt(2); null: it does not grow.
          {"length_spans", s.s1 > 0 ? num(s.s0 / s.s1) : json(nullptr)},
          {"t", num(s.t)},
          {"designs", s.designs},
          {"points", s.points}};
}

DiscrepancyScale scale_from_json(const json& j, const std::string& where) {
  DiscrepancyScale s;
  if (!j.is_object()) throw core::InputError(where, j.dump().substr(0, 80), "an object {s0, s1, t, ...}");
  auto get = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number() || !(j[key].get<double>() >= 0) ||
        !std::isfinite(j[key].get<double>()))
      throw core::InputError(where + "." + key, j.contains(key) ? j[key].dump() : "(missing)",
                             "a finite number >= 0");
    return j[key].get<double>();
  };
  s.available = j.contains("available") && j["available"].is_boolean() && j["available"].get<bool>();
  if (!s.available) return s;
  s.s0 = get("s0");
  s.s1 = get("s1");
  s.t = get("t");
  if (j.contains("designs") && j["designs"].is_number_integer()) s.designs = j["designs"].get<int>();
  if (j.contains("points") && j["points"].is_number_integer()) s.points = j["points"].get<int>();
  return s;
}

}  // namespace

double DiscrepancyScale::sigma(double distance_spans) const {
  if (!available || !std::isfinite(distance_spans)) return kNaN;
  return std::sqrt(s0 * s0 + s1 * s1 * distance_spans * distance_spans);
}

DiscrepancyScale fit_discrepancy_scale(std::span<const DiscrepancyPoint> points, double confidence) {
  DiscrepancyScale out;
  std::vector<DiscrepancyPoint> pts;
  for (const auto& p : points)
    if (std::isfinite(p.residual) && std::isfinite(p.distance) && std::isfinite(p.noise_variance))
      pts.push_back(p);
  std::set<std::size_t> designs;
  for (const auto& p : pts) designs.insert(p.design);
  out.designs = static_cast<int>(designs.size());
  out.points = static_cast<int>(pts.size());
  // Two scale parameters from fewer than three independent designs: no estimate worth a band.
  if (designs.size() < 3) return out;
  // A grid in ln s0 x (0, ln s1), refined twice around its best point: the likelihood of two scales is
  // cheap (a few hundred points), has ridges where the distances barely differ, and a grid finds its
  // maximum without a starting point. s0 >= 1e-4 (a relative error of 1e-4 in the attempts)
  // keeps the variance positive where the observations carry no noise (d50, Ep).
  double lo0 = std::log(1e-4), hi0 = std::log(50.0), lo1 = std::log(1e-4), hi1 = std::log(100.0);
  double best = std::numeric_limits<double>::infinity(), b0 = 1e-4, b1 = 0;
  constexpr int kGrid = 60;
  for (int pass = 0; pass < 3; ++pass) {
    const double h0 = (hi0 - lo0) / kGrid, h1 = (hi1 - lo1) / kGrid;
    for (int a = 0; a <= kGrid; ++a) {
      const double s0 = std::exp(lo0 + a * h0);
      for (int b = -1; b <= kGrid; ++b) {
        const double s1 = b < 0 ? 0.0 : std::exp(lo1 + b * h1);
        const double v = nll(pts, s0, s1);
        if (v < best) {
          best = v;
          b0 = s0;
          b1 = s1;
        }
      }
    }
    const double l0 = std::log(b0);
    lo0 = std::max(std::log(1e-4), l0 - 2 * h0);
    hi0 = l0 + 2 * h0;
    const double l1 = b1 > 0 ? std::log(b1) : lo1;
    lo1 = l1 - 2 * h1;
    hi1 = l1 + 2 * h1;
  }
  out.available = true;
  out.s0 = b0;
  out.s1 = b1;
  out.t = t_multiplier(confidence, std::max(1, out.designs - 2));
  return out;
}

Discrepancy fit_discrepancy(const FitResult& fit, const std::vector<DesignData>& data) {
  Discrepancy out;
  // Folds, domain designs and data designs with passings are in the same order (fit_model and
  // fit_domain both skip the probe-only designs).
  std::vector<std::size_t> used;  // indices into data (and fit.fitted) of the designs with passings
  for (std::size_t i = 0; i < data.size(); ++i)
    if (!data[i].observed.classes.empty()) used.push_back(i);
  if (fit.leave_one_out.size() != used.size() || fit.domain.designs.size() != used.size()) return out;
  std::vector<DiscrepancyPoint> pass, d50, ep;
  // One design's comparison (held out, or fitted) at distance `dist` as points of the three quantities.
  auto add = [&](std::size_t j, const std::vector<ClassComparison>& cc, double dist) {
    const DesignData& dd = data[used[j]];
    const double a = std::min(dd.design.aperture_x, dd.design.aperture_y);
    for (const auto& c : cc) {
      if (!(c.diameter < a)) continue;  // cannot pass: no discrepancy to learn
      const double p = c.predicted_percent / 100.0;
      if (!(p > kEdge && p < 1 - kEdge)) continue;  // structural by the model
      const auto it =
          std::find_if(dd.observed.classes.begin(), dd.observed.classes.end(),
                       [&](const auto& o) { return std::abs(o.diameter - c.diameter) <= 1e-6 * c.diameter; });
      if (it == dd.observed.classes.end()) continue;
      const double n = core::binomial_trials(*it);
      const double passed = c.observed_percent / 100.0 * n;
      // At least kCounts passed and kCounts not passed: the cll of a count is then close to normal with
      // its delta-method variance. A class that passed whole (2,000 of 2,000) has no finite cll,
      // and shrunk by half a count it is biased by several units against a model at 0.99999 (measured on
      // the synthetic series: such points alone drove the scale to 4 per span); it carries nothing on
      // the discrepancy of the classes a band is read for.
      if (!(passed >= kCounts && n - passed >= kCounts)) continue;
      // The observed proportion shrunk by half a count (as the fit's weights); its counting variance
      // on the cll scale, times the dispersion, makes it weigh what it is worth.
      const double po = (passed + 0.5) / (n + 1.0);
      pass.push_back({j, dist, cll(po) - cll(p), std::max(1.0, it->dispersion) * cll_variance(po, n)});
    }
    const auto so = summary_of(cc, true), sp = summary_of(cc, false);
    if (std::isfinite(so.d50) && std::isfinite(sp.d50) && so.d50 > 0 && sp.d50 > 0)
      d50.push_back({j, dist, std::log(so.d50 / sp.d50), 0.0});
    if (std::isfinite(so.ep) && std::isfinite(sp.ep) && so.ep > 0 && sp.ep > 0)
      ep.push_back({j, dist, std::log(so.ep / sp.ep), 0.0});
  };
  for (std::size_t j = 0; j < used.size(); ++j) {
    const auto& loo = fit.leave_one_out[j];
    if (loo.classes.empty()) continue;
    // Held out: at its distance from the remaining designs (the whole domain's spans).
    add(j, loo.classes, nearest_design_spans(fit.domain, design_point(fit.domain, j), j));
    // Fitted: at distance 0, where it is a calibration design. In-sample residuals understate the error
    // there a little (the fit has seen them), but without them s0 and s1 rest on held-out distances that
    // barely differ (0.35 to 0.7 spans on the shape series) and s0 is not determined.
    if (used[j] < fit.fitted.size()) add(j, fit.fitted[used[j]], 0.0);
  }
  out.passing = fit_discrepancy_scale(pass, fit.confidence);
  out.d50 = fit_discrepancy_scale(d50, fit.confidence);
  out.ep = fit_discrepancy_scale(ep, fit.confidence);
  return out;
}

PredictionBands total_bands(const PredictionBands& pb, const Discrepancy& dis, double distance_spans) {
  PredictionBands out = pb;
  const double hd = dis.passing.half_width(distance_spans);
  for (auto& c : out.classes) {
    Band& b = c.passing;
    const double f = b.value;
    if (!(f > kEdge && f < 1 - kEdge)) continue;  // structural: the point
    // The parameter band's half-width on the cll scale (the band is symmetric on the logit scale, so
    // not quite on this one: the wider side is taken); none without a covariance (the discrepancy alone
    // then makes the band). An end that rounds to 0 or 1 leaves the other side to measure it.
    double hp = 0;
    if (pb.has_bands) {
      const double x = cll(f), lo = b.low > 0 ? x - cll(b.low) : kNaN,
                   hi = b.high < 1 ? cll(b.high) - x : kNaN;
      hp = std::isfinite(lo) && std::isfinite(hi) ? std::max(lo, hi) : std::isfinite(lo) ? lo : hi;
    }
    const double h = std::hypot(hp, hd);
    if (!std::isfinite(h)) {
      b.low = b.high = kNaN;
      continue;
    }
    b.low = cll_inverse(cll(f) - h);
    b.high = cll_inverse(cll(f) + h);
  }
  // d50 and Ep on the ln scale: the parameter band's relative half-width combined with the discrepancy's.
  auto widen = [&](Band& b, const DiscrepancyScale& s) {
    if (!(std::isfinite(b.value) && b.value > 0)) {
      b.low = b.high = kNaN;
      return;
    }
    const double hp = pb.has_bands ? 0.5 * (b.high - b.low) / b.value : 0.0;
    const double h = std::hypot(hp, s.half_width(distance_spans));
    b.low = std::isfinite(h) ? b.value * std::exp(-h) : kNaN;
    b.high = std::isfinite(h) ? b.value * std::exp(h) : kNaN;
  };
  widen(out.d50, dis.d50);
  widen(out.ep, dis.ep);
  // Imperfection Ep / d50: its discrepancy was not learned on its own; no total band.
  out.imperfection.low = out.imperfection.high = kNaN;
  out.has_bands = dis.available() && std::isfinite(hd);
  return out;
}

json discrepancy_to_json(const Discrepancy& d) {
  return {{"method",
           "leave-one-design-out residuals; sigma(dist)^2 = s0^2 + (s1 dist)^2 by maximum likelihood; total "
           "half-width sqrt(h_par^2 + (t sigma)^2) (docs/models.md, \"Model discrepancy\")"},
          {"distance", "distance_spans from the nearest calibration design (domain)"},
          {"passing", scale_json(d.passing, "cloglog")},
          {"d50", scale_json(d.d50, "ln")},
          {"ep", scale_json(d.ep, "ln")}};
}

Discrepancy discrepancy_from_json(const json& j, const std::string& origin) {
  const std::string where = origin + ": discrepancy";
  if (!j.is_object()) throw core::InputError(where, j.dump().substr(0, 80), "an object {passing, d50, ep}");
  Discrepancy d;
  for (auto [key, scale] : {std::pair{"passing", &d.passing}, {"d50", &d.d50}, {"ep", &d.ep}}) {
    if (!j.contains(key))
      throw core::InputError(where + "." + key, "(missing)", "an object {s0, s1, t, ...}");
    *scale = scale_from_json(j[key], where + "." + key);
  }
  return d;
}

void add_partition_total_keys(nlohmann::json& out, const PredictionBands& total) {
  const auto mm = [](double m) {
    return std::isfinite(m) ? nlohmann::json(1e3 * m) : nlohmann::json(nullptr);
  };
  out["d50_mm_total_low"] = mm(total.d50.low);
  out["d50_mm_total_high"] = mm(total.d50.high);
  out["ep_mm_total_low"] = mm(total.ep.low);
  out["ep_mm_total_high"] = mm(total.ep.high);
}

}  // namespace sift::calibration
