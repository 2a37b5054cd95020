// Attempt statistics and passings from event rows (DESIGN.md §3).
#include "sift/core/attempt_stats.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "sift/core/errors.hpp"

namespace sift::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::size_t class_index(std::int32_t size_class, std::size_t n_classes, const char* table) {
  if (size_class < 0 || static_cast<std::size_t>(size_class) >= n_classes)
    throw InputError(
        std::string(table) + " size_class", std::to_string(size_class),
        "0.." + std::to_string(static_cast<long long>(n_classes) - 1) + " (the case's feed classes)");
  return static_cast<std::size_t>(size_class);
}

}  // namespace

Interval wilson_interval(std::int64_t successes, std::int64_t trials, double z) {
  if (trials <= 0) return {0.0, 1.0};
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  // Clamp only the rounding: at p = 0 or 1 the exact bound is 0 or 1 but arithmetic can miss it by an ulp.
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double geometric_law_p_value(std::span<const std::int64_t> histogram) {
  double n = 0, sum_k = 0;
  for (std::size_t i = 0; i < histogram.size(); ++i) {
    n += static_cast<double>(histogram[i]);
    sum_k += static_cast<double>(histogram[i]) * static_cast<double>(i + 1);
  }
  if (n <= 0) return kNaN;
  const double p = n / sum_k;  // maximum-likelihood estimate 1 / mean
  const double q = 1 - p;

  // Pool from k = 1 upward into bins of >= 5 expected. `tail` is the expected count at k or beyond; once
  // what lies beyond k drops below 5 the rest (observed and expected, to infinity) joins the current bin.
  struct Bin {
    double observed = 0, expected = 0;
  };
  std::vector<Bin> bins;
  Bin acc;
  double tail = n;
  for (std::size_t i = 0; tail > 0; ++i) {
    acc.observed += i < histogram.size() ? static_cast<double>(histogram[i]) : 0.0;
    acc.expected += tail * p;  // n p q^(k-1)
    tail *= q;
    if (tail < 5) {
      for (std::size_t j = i + 1; j < histogram.size(); ++j)
        acc.observed += static_cast<double>(histogram[j]);
      acc.expected += tail;
      break;
    }
    if (acc.expected >= 5) {
      bins.push_back(acc);
      acc = {};
    }
  }
  // The closing bin can itself be short of 5 expected; it then joins the previous one.
  if (acc.expected > 0 || acc.observed > 0) {
    if (acc.expected < 5 && !bins.empty()) {
      bins.back().observed += acc.observed;
      bins.back().expected += acc.expected;
    } else {
      bins.push_back(acc);
    }
  }
  double chi2 = 0;
  for (const auto& b : bins) chi2 += (b.observed - b.expected) * (b.observed - b.expected) / b.expected;
  const int dof = static_cast<int>(bins.size()) - 2;
  if (dof < 1) return kNaN;
  return gsl_cdf_chisq_Q(chi2, dof);
}

std::vector<AttemptClassStats> compute_attempt_stats(std::span<const double> diameters,
                                                     std::span<const AttemptEvent> attempts,
                                                     std::span<const OutflowEvent> outflow,
                                                     std::span<const FeedEvent> feed, double steady_from_s) {
  const std::size_t nc = diameters.size();
  std::vector<AttemptClassStats> out(nc);
  for (std::size_t c = 0; c < nc; ++c) out[c].diameter = diameters[c];

  for (const auto& a : attempts) {
    const std::size_t c = class_index(a.size_class, nc, "events/attempts");
    if (a.time_s < steady_from_s || a.outcome == AttemptOutcome::kOpen) continue;
    ++out[c].attempts;
    if (a.outcome == AttemptOutcome::kPass) ++out[c].passes;
  }

  // Where each particle was released, for the deck length it travelled before it left.
  std::unordered_map<std::uint64_t, double> fed_y;
  fed_y.reserve(feed.size());
  for (const auto& f : feed) {
    class_index(f.size_class, nc, "events/feed");
    fed_y.emplace(f.particle, f.y);
  }

  std::vector<double> attempts_left(nc, 0), travel(nc, 0), residence(nc, 0), sum_k(nc, 0);
  std::vector<std::int64_t> left(nc, 0), passed(nc, 0);
  for (const auto& o : outflow) {
    const std::size_t c = class_index(o.size_class, nc, "events/outflow");
    if (o.time_s < steady_from_s) continue;
    ++left[c];
    residence[c] += o.time_s - o.fed_time_s;
    if (auto it = fed_y.find(o.particle); it != fed_y.end()) {
      attempts_left[c] += o.attempts;
      travel[c] += o.y - it->second;
    }
    if (o.kind == OutflowKind::kUndersize) {
      if (o.attempts < 1)
        throw InputError("events/outflow attempts", std::to_string(o.attempts),
                         ">= 1 for an undersize particle (the passing attempt counts)");
      auto& h = out[c].attempts_to_pass_histogram;
      if (h.size() < static_cast<std::size_t>(o.attempts)) h.resize(static_cast<std::size_t>(o.attempts), 0);
      ++h[static_cast<std::size_t>(o.attempts) - 1];
      ++passed[c];
      sum_k[c] += o.attempts;
    }
  }

  for (std::size_t c = 0; c < nc; ++c) {
    auto& s = out[c];
    s.p_single_attempt =
        s.attempts > 0 ? static_cast<double>(s.passes) / static_cast<double>(s.attempts) : kNaN;
    const Interval ci = wilson_interval(s.passes, s.attempts);
    s.p_ci_low = ci.low;
    s.p_ci_high = ci.high;
    s.mean_attempts_to_pass = passed[c] > 0 ? sum_k[c] / static_cast<double>(passed[c]) : kNaN;
    s.geometric_law_p_value = geometric_law_p_value(s.attempts_to_pass_histogram);
    s.attempts_per_m = travel[c] > 0 ? attempts_left[c] / travel[c] : kNaN;
    s.mean_residence_time_s = left[c] > 0 ? residence[c] / static_cast<double>(left[c]) : kNaN;
  }
  return out;
}

PassingResult compute_passing(const ScreenDesign& design, std::span<const double> diameters,
                              std::span<const OutflowEvent> outflow, std::span<const FeedEvent> feed,
                              double steady_from_s, int segments) {
  if (segments < 1) throw InputError("run.segments", std::to_string(segments), ">= 1");
  if (!(design.length > 0)) throw InputError("deck.length", std::to_string(design.length), "> 0");
  const std::size_t nc = diameters.size();
  PassingResult r;
  r.design = design;
  r.classes.resize(nc);
  std::vector<std::vector<double>> segment_mass(nc,
                                                std::vector<double>(static_cast<std::size_t>(segments), 0));
  for (std::size_t c = 0; c < nc; ++c) r.classes[c].diameter = diameters[c];

  for (const auto& f : feed) {
    const std::size_t c = class_index(f.size_class, nc, "events/feed");
    if (f.time_s < steady_from_s) continue;
    r.classes[c].fed_count += 1;
    r.classes[c].fed_mass_kg += f.mass_kg;
  }
  for (const auto& o : outflow) {
    const std::size_t c = class_index(o.size_class, nc, "events/outflow");
    if (o.time_s < steady_from_s) continue;
    r.classes[c].leaving_count += 1;
    r.classes[c].leaving_mass_kg += o.mass_kg;
    if (o.kind != OutflowKind::kUndersize) continue;
    r.classes[c].passed_count += 1;
    r.classes[c].passed_mass_kg += o.mass_kg;
    // A particle can pass a hole that straddles y = L or sit a rounding error outside [0, L]: it belongs
    // to the end segment, not outside the deck.
    const double s = std::floor(o.y / design.length * segments);
    const auto k = static_cast<std::size_t>(std::clamp(s, 0.0, static_cast<double>(segments - 1)));
    segment_mass[c][k] += o.mass_kg;
  }
  for (std::size_t c = 0; c < nc; ++c) {
    auto& cp = r.classes[c];
    const double out = cp.leaving_mass_kg;
    cp.fraction_passing = out > 0 ? cp.passed_mass_kg / out : 0.0;
    cp.along_deck_fraction.resize(static_cast<std::size_t>(segments));
    for (std::size_t k = 0; k < cp.along_deck_fraction.size(); ++k)
      cp.along_deck_fraction[k] = out > 0 ? segment_mass[c][k] / out : 0.0;
  }
  return r;
}

double mass_balance_error_kg(std::span<const ClassSummary> summary) {
  // All spheres of a class have one mass, so the balance is kept in counts (integers: exact) and
  // weighed with the class's particle mass. Subtracting the float masses instead would report the
  // rounding of count x mass (~1e-20 kg) as an imbalance.
  double e = 0;
  for (const auto& s : summary) {
    const std::int64_t missing = s.fed_count - s.undersize_count - s.oversize_count - s.on_deck_count;
    const double particle_mass = s.fed_count > 0 ? s.fed_mass_kg / static_cast<double>(s.fed_count) : 0.0;
    e += std::abs(static_cast<double>(missing)) * particle_mass;
  }
  return e;
}

}  // namespace sift::core
