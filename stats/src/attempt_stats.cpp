// Attempt statistics and passings from event rows (docs/physics.md, "Attempt statistics without censoring
// bias").
#include "sift/stats/attempt_stats.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <array>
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

Interval dispersed_wilson_interval(double fraction, double trials, double dispersion, double z) {
  if (!(trials > 0)) return {0.0, 1.0};
  const double n = trials / std::max(1.0, dispersion);
  const double p = std::clamp(fraction, 0.0, 1.0);
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

RatioOfSums ratio_of_sums(std::span<const double> y, std::span<const double> x) {
  RatioOfSums r;
  double sy = 0, sx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sy += y[i];
    sx += x[i];
  }
  r.clusters = static_cast<std::int64_t>(x.size());
  if (!(sx > 0)) {
    r.estimate = r.variance = kNaN;
    return r;
  }
  r.estimate = sy / sx;
  if (x.size() < 2) {
    r.variance = kNaN;
    return r;
  }
  double ss = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double e = y[i] - r.estimate * x[i];
    ss += e * e;
  }
  const double n = static_cast<double>(x.size());
  r.variance = n / (n - 1) * ss / (sx * sx);
  return r;
}

Interval log_ratio_interval(const RatioOfSums& r, double z) {
  if (!std::isfinite(r.variance) || !std::isfinite(r.estimate)) return {kNaN, kNaN};
  if (r.estimate <= 0) return {0.0, 0.0};
  const double f = std::exp(z * std::sqrt(r.variance) / r.estimate);
  return {r.estimate / f, r.estimate * f};
}

ClusteredRate clustered_rate(std::span<const AttemptHistory> histories, double z) {
  ClusteredRate r;
  for (const auto& h : histories) {
    if (h.attempts <= 0) continue;  // a particle without attempts carries no information on p
    ++r.clusters;
    r.attempts += h.attempts;
    r.passes += h.passed ? 1 : 0;
  }
  if (r.attempts == 0) {
    r.estimate = kNaN;
    return r;
  }
  const double a_tot = static_cast<double>(r.attempts);
  const double p = static_cast<double>(r.passes) / a_tot;
  r.estimate = p;
  // Linearised variance of the ratio estimator sum(d_i) / sum(a_i) over independent particles i: the
  // residuals d_i - p a_i carry whatever makes one particle's attempts alike (its size within the class,
  // where on the deck and in how deep a bed it makes them), which the binomial variance p (1 - p) / A
  // treats as independent. Their ratio is the dispersion factor.
  if (r.clusters >= 2 && p > 0 && p < 1) {
    std::vector<double> d, a;
    d.reserve(static_cast<std::size_t>(r.clusters));
    a.reserve(static_cast<std::size_t>(r.clusters));
    for (const auto& h : histories) {
      if (h.attempts <= 0) continue;
      d.push_back(h.passed ? 1.0 : 0.0);
      a.push_back(static_cast<double>(h.attempts));
    }
    const double v_binomial = p * (1 - p) / a_tot;
    r.dispersion = std::max(1.0, ratio_of_sums(d, a).variance / v_binomial);
  }
  const Interval ci = dispersed_wilson_interval(p, a_tot, r.dispersion, z);
  r.ci_low = ci.low;
  r.ci_high = ci.high;
  return r;
}

LifeTable life_table(std::span<const AttemptHistory> histories) {
  LifeTable t;
  std::int32_t k_max = 0;
  for (const auto& h : histories) {
    if (h.attempts < 0 || (h.passed && h.attempts < 1))
      throw InputError("attempt history attempts", std::to_string(h.attempts),
                       ">= 0, and >= 1 for a particle that passed (the passing attempt counts)");
    k_max = std::max(k_max, h.attempts);
  }
  // ends[k] = particles whose history ends at attempt k; passes_at[k] = of them, those that passed.
  std::vector<std::int64_t> ends(static_cast<std::size_t>(k_max) + 1, 0), passes_at(ends.size(), 0);
  for (const auto& h : histories) {
    ++ends[static_cast<std::size_t>(h.attempts)];
    if (h.passed) ++passes_at[static_cast<std::size_t>(h.attempts)];
    ++t.particles;
    t.attempts += h.attempts;
    t.passes += h.passed ? 1 : 0;
  }
  t.p_per_attempt = t.attempts > 0 ? static_cast<double>(t.passes) / static_cast<double>(t.attempts) : kNaN;
  std::int64_t at_risk = t.particles - ends[0];  // particles with >= 1 attempt
  for (std::int32_t k = 1; k <= k_max; ++k) {
    HazardRow row;
    row.attempt = k;
    row.at_risk = at_risk;
    row.passes = passes_at[static_cast<std::size_t>(k)];
    row.hazard = at_risk > 0 ? static_cast<double>(row.passes) / static_cast<double>(at_risk) : kNaN;
    const Interval ci = wilson_interval(row.passes, row.at_risk);
    row.ci_low = ci.low;
    row.ci_high = ci.high;
    t.rows.push_back(row);
    at_risk -= ends[static_cast<std::size_t>(k)];
  }

  // Constant hazard: pool attempt numbers into bins with >= 5 expected passes and failures, compare the
  // bins' passes with at-risk x p. Under independent attempts of one p each attempt is a Bernoulli trial
  // given the past, so the standardised bin totals are asymptotically independent normals (the argument
  // of the log-rank test) and the statistic is chi-square with K - 1 degrees of freedom (p estimated).
  t.constant_hazard_p_value = kNaN;
  const double p = t.p_per_attempt;
  if (!(p > 0 && p < 1)) return t;
  struct Bin {
    double at_risk = 0, passes = 0;
  };
  std::vector<Bin> bins;
  Bin acc;
  for (const auto& row : t.rows) {
    acc.at_risk += static_cast<double>(row.at_risk);
    acc.passes += static_cast<double>(row.passes);
    if (acc.at_risk * p >= 5 && acc.at_risk * (1 - p) >= 5) {
      bins.push_back(acc);
      acc = {};
    }
  }
  if (acc.at_risk > 0) {  // the short tail joins the last full bin
    if (bins.empty()) {
      bins.push_back(acc);
    } else {
      bins.back().at_risk += acc.at_risk;
      bins.back().passes += acc.passes;
    }
  }
  if (bins.size() < 2) return t;
  double chi2 = 0;
  for (const auto& b : bins) {
    const double e = b.at_risk * p;
    chi2 += (b.passes - e) * (b.passes - e) / (e * (1 - p));
  }
  t.constant_hazard_dof = static_cast<int>(bins.size()) - 1;
  t.constant_hazard_p_value = gsl_cdf_chisq_Q(chi2, t.constant_hazard_dof);
  return t;
}

std::vector<AttemptClassStats> compute_attempt_stats(std::span<const double> diameters,
                                                     std::span<const AttemptEvent> attempts,
                                                     std::span<const OutflowEvent> outflow,
                                                     std::span<const FeedEvent> feed, double steady_from_s) {
  const std::size_t nc = diameters.size();
  std::vector<AttemptClassStats> out(nc);
  for (std::size_t c = 0; c < nc; ++c) out[c].diameter = diameters[c];

  // Two groupings of the attempts by particle. `window`: the attempts made in the steady window, for
  // p = passes / attempts and its interval clustered by particle. `cohort`: the whole histories of the
  // particles fed in the window, for the life table (a particle fed earlier would enter it part-way).
  struct Tagged {
    std::size_t cls;
    AttemptHistory h;
  };
  std::unordered_map<std::uint64_t, Tagged> window, cohort;
  for (const auto& f : feed)
    if (f.time_s >= steady_from_s)
      cohort.emplace(f.particle, Tagged{class_index(f.size_class, nc, "events/feed"), {}});
  for (const auto& a : attempts) {
    const std::size_t c = class_index(a.size_class, nc, "events/attempts");
    if (a.outcome == AttemptOutcome::kOpen) continue;
    const bool pass = a.outcome == AttemptOutcome::kPass;
    if (auto it = cohort.find(a.particle); it != cohort.end()) {
      ++it->second.h.attempts;
      it->second.h.passed = it->second.h.passed || pass;
    }
    if (a.time_s < steady_from_s) continue;
    ++out[c].attempts;
    if (pass) ++out[c].passes;
    auto& w = window.try_emplace(a.particle, Tagged{c, {}}).first->second;
    ++w.h.attempts;
    w.h.passed = w.h.passed || pass;
  }
  // The same by kind: the window's attempts of each kind per particle (for each kind's p), and each
  // particle's whole history of each kind (for each kind's attempts per metre). A kind is only known when
  // every row carries one.
  const bool kinds_known =
      !attempts.empty() && std::none_of(attempts.begin(), attempts.end(), [](const AttemptEvent& a) {
        return a.kind != AttemptKind::kLanding && a.kind != AttemptKind::kCrossing;
      });
  std::array<std::unordered_map<std::uint64_t, Tagged>, 2> window_kind;
  std::unordered_map<std::uint64_t, std::array<std::int32_t, 2>> kind_count;
  if (kinds_known) {
    for (const auto& a : attempts) {
      if (a.outcome == AttemptOutcome::kOpen) continue;
      const std::size_t k = a.kind == AttemptKind::kCrossing ? 1 : 0;
      ++kind_count[a.particle][k];
      if (a.time_s < steady_from_s) continue;
      const std::size_t c = static_cast<std::size_t>(a.size_class);  // checked above
      auto& w = window_kind[k].try_emplace(a.particle, Tagged{c, {}}).first->second;
      ++w.h.attempts;
      w.h.passed = w.h.passed || a.outcome == AttemptOutcome::kPass;
    }
  }
  auto by_class = [nc](const std::unordered_map<std::uint64_t, Tagged>& m) {
    std::vector<std::vector<AttemptHistory>> v(nc);
    for (const auto& [id, t] : m) v[t.cls].push_back(t.h);
    return v;
  };
  const auto window_histories = by_class(window), cohort_histories = by_class(cohort);
  const std::array<std::vector<std::vector<AttemptHistory>>, 2> kind_histories = {by_class(window_kind[0]),
                                                                                  by_class(window_kind[1])};

  // Where each particle was released, for the deck length it travelled before it left.
  std::unordered_map<std::uint64_t, double> fed_y;
  fed_y.reserve(feed.size());
  for (const auto& f : feed) {
    class_index(f.size_class, nc, "events/feed");
    fed_y.emplace(f.particle, f.y);
  }

  std::vector<double> attempts_left(nc, 0), travel(nc, 0), residence(nc, 0), sum_k(nc, 0);
  // Per particle that left, its attempts and the deck it travelled: the clusters of attempts per metre.
  std::vector<std::vector<double>> particle_attempts(nc), particle_travel(nc);
  std::array<std::vector<std::vector<double>>, 2> particle_kind_attempts{
      std::vector<std::vector<double>>(nc), std::vector<std::vector<double>>(nc)};
  std::vector<std::int64_t> left(nc, 0), passed(nc, 0);
  for (const auto& o : outflow) {
    const std::size_t c = class_index(o.size_class, nc, "events/outflow");
    if (o.time_s < steady_from_s) continue;
    ++left[c];
    residence[c] += o.time_s - o.fed_time_s;
    if (auto it = fed_y.find(o.particle); it != fed_y.end()) {
      attempts_left[c] += o.attempts;
      travel[c] += o.y - it->second;
      particle_attempts[c].push_back(o.attempts);
      particle_travel[c].push_back(o.y - it->second);
      if (kinds_known) {
        const auto kc = kind_count.find(o.particle);
        for (std::size_t k = 0; k < 2; ++k)
          particle_kind_attempts[k][c].push_back(kc == kind_count.end() ? 0.0 : kc->second[k]);
      }
    }
    if (o.kind == OutflowKind::kUndersize) {
      if (o.attempts < 1 || o.attempts > kMaxAttemptsPerParticle)
        throw InputError("events/outflow attempts", std::to_string(o.attempts),
                         "1.." + std::to_string(kMaxAttemptsPerParticle) +
                             " for an undersize particle (the passing attempt counts)");
      auto& h = out[c].attempts_to_pass_histogram;
      if (h.size() < static_cast<std::size_t>(o.attempts)) h.resize(static_cast<std::size_t>(o.attempts), 0);
      ++h[static_cast<std::size_t>(o.attempts) - 1];
      ++passed[c];
      sum_k[c] += o.attempts;
    }
  }

  for (std::size_t c = 0; c < nc; ++c) {
    auto& s = out[c];
    const ClusteredRate rate = clustered_rate(window_histories[c]);
    s.p_single_attempt = rate.estimate;
    s.p_ci_low = rate.ci_low;
    s.p_ci_high = rate.ci_high;
    s.p_dispersion = rate.dispersion;
    s.mean_attempts_to_pass = passed[c] > 0 ? sum_k[c] / static_cast<double>(passed[c]) : kNaN;
    LifeTable table = life_table(cohort_histories[c]);
    s.hazard = std::move(table.rows);
    s.life_table_particles = table.particles;
    s.constant_hazard_p_value = table.constant_hazard_p_value;
    s.constant_hazard_dof = table.constant_hazard_dof;
    // The histogram of attempts at passage alone is truncated by censoring (a particle that leaves as
    // oversize after 30 failures is missing from it), so the geometric law is tested on the life table.
    s.geometric_law_p_value = table.constant_hazard_p_value;
    s.attempts_per_m = travel[c] > 0 ? attempts_left[c] / travel[c] : kNaN;
    const Interval apm = log_ratio_interval(ratio_of_sums(particle_attempts[c], particle_travel[c]));
    s.attempts_per_m_ci_low = apm.low;
    s.attempts_per_m_ci_high = apm.high;
    s.mean_residence_time_s = left[c] > 0 ? residence[c] / static_cast<double>(left[c]) : kNaN;
    if (!kinds_known) continue;
    for (std::size_t k = 0; k < 2; ++k) {
      AttemptKindStats& ks = k == 0 ? s.landing : s.crossing;
      const ClusteredRate kr = clustered_rate(kind_histories[k][c]);
      ks.attempts = kr.attempts;
      ks.passes = kr.passes;
      ks.p = kr.estimate;
      ks.p_ci_low = kr.attempts > 0 ? kr.ci_low : kNaN;
      ks.p_ci_high = kr.attempts > 0 ? kr.ci_high : kNaN;
      const RatioOfSums per_m = ratio_of_sums(particle_kind_attempts[k][c], particle_travel[c]);
      const Interval pm = log_ratio_interval(per_m);
      ks.per_m = per_m.estimate;
      ks.per_m_ci_low = pm.low;
      ks.per_m_ci_high = pm.high;
    }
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
    // to the end segment, not outside the deck. A y that is not a number belongs nowhere (clamping NaN
    // gives NaN, and its cast to an index is undefined).
    if (!std::isfinite(o.y))
      throw InputError("events/outflow y", std::to_string(o.y), "a finite along-deck position (m)");
    const double s = std::floor(o.y / design.length * segments);
    const auto k = static_cast<std::size_t>(std::clamp(s, 0.0, static_cast<double>(segments - 1)));
    segment_mass[c][k] += o.mass_kg;
  }
  // Dispersion of the passing over time: the window cut into kPassingBlocks equal spans of leaving time,
  // the Pearson statistic of the blocks' passed counts against one common fraction, per degree of
  // freedom. Particles leave in bursts that share a bed state (a deep moment of the bed holds back a
  // whole group), which makes the counts over-dispersed against the binomial law.
  double t_end = steady_from_s;
  for (const auto& o : outflow) t_end = std::max(t_end, o.time_s);
  const double span = t_end - steady_from_s;
  std::vector<std::array<double, 2>> blocks(nc * kPassingBlocks, {0.0, 0.0});  // {left, passed}
  for (const auto& o : outflow) {
    if (o.time_s < steady_from_s || !(span > 0)) continue;
    const auto b = static_cast<std::size_t>(
        std::min<double>(kPassingBlocks - 1, std::floor((o.time_s - steady_from_s) / span * kPassingBlocks)));
    auto& cell = blocks[static_cast<std::size_t>(o.size_class) * kPassingBlocks + b];
    cell[0] += 1;
    if (o.kind == OutflowKind::kUndersize) cell[1] += 1;
  }
  for (std::size_t c = 0; c < nc; ++c) {
    auto& cp = r.classes[c];
    const double n_all = cp.leaving_count, p_all = n_all > 0 ? cp.passed_count / n_all : 0.0;
    double chi2 = 0;
    int used = 0;
    for (std::size_t b = 0; b < kPassingBlocks; ++b) {
      const auto& cell = blocks[c * kPassingBlocks + b];
      if (cell[0] <= 0) continue;
      ++used;
      const double e = cell[0] * p_all;
      if (p_all > 0 && p_all < 1) chi2 += (cell[1] - e) * (cell[1] - e) / (e * (1 - p_all));
    }
    cp.dispersion = used >= 2 ? std::max(1.0, chi2 / (used - 1)) : 1.0;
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

WindowChecks check_window(const RunData& run, double tolerance, double min_leaving) {
  WindowChecks w;
  w.window_s = run.end_time_s - run.config.run.steady_from_s;
  w.feed_rate_kg_s = run.config.feed.mass_rate_kg_s;
  double fed = 0, out = 0;
  for (const auto& c : run.passing.classes) {
    fed += c.fed_mass_kg;
    out += c.leaving_mass_kg;
  }
  if (w.window_s > 0) {
    w.fed_rate_kg_s = fed / w.window_s;
    w.outflow_rate_kg_s = out / w.window_s;
  }
  w.outflow_to_feed = w.feed_rate_kg_s > 0 ? w.outflow_rate_kg_s / w.feed_rate_kg_s : kNaN;
  w.steady = std::abs(w.outflow_to_feed - 1.0) <= tolerance;
  const double a_min = std::min(run.config.design.aperture_x, run.config.design.aperture_y);
  w.min_leaving_passable = kNaN;
  for (const auto& c : run.passing.classes) {
    if (!(c.diameter < a_min)) continue;
    if (!(c.leaving_count >= w.min_leaving_passable)) {  // NaN compares false: the first class sets it
      w.min_leaving_passable = c.leaving_count;
      w.min_leaving_diameter = c.diameter;
    }
  }
  w.enough_leaving = w.min_leaving_passable >= min_leaving;
  return w;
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
