#include "sift/calibration/fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "sift/core/errors.hpp"

namespace sift::calibration {
namespace {

using process_models::AttemptKindPrediction;
using process_models::mean_p_per_attempt;
using process_models::ModelEntry;

/// Standard deviation of a binomial proportion with expected value mu out of n trials. The proportion
/// is shrunk towards 1/2 by half a count (Jeffreys-type) so that a proportion at exactly 0 or 1 keeps a
/// finite weight: an exact 0 of 10,000 is strong evidence, not infinite evidence.
/// `dispersion` (>= 1) is the data's variance over the binomial one (particles that leave in bursts,
/// attempts clustered by particle: docs/physics.md, "Intervals"), so that a fit to over-dispersed data
/// weighs each point by what it is really worth.
double binomial_sigma(double mu, double n, double dispersion = 1.0) {
  const double p = (mu * n + 0.5) / (n + 1.0);
  return std::sqrt(std::max(1.0, dispersion) * p * (1.0 - p) / n);
}

/// The same at a model's proportion, for the weights of the reweighted fits. A model proportion inside
/// (0, 1) is an expectation, not a count to be shrunk: its variance is mu (1 - mu) / n. Shrunk as above, a
/// near-certain class (mu = 0.9999 of 2,000) got 1.9 times its standard deviation, which pulled the
/// residual variance below one and the parameter and prediction intervals below their nominal coverage
/// (tests/calibration/test_bands.cpp: 200 synthetic sets, class bands 90 % against 92 % now, nominal
/// 95 %). The floor of a tenth of a count keeps a finite weight where the model gives exactly 0 or 1.
double model_binomial_sigma(double mu, double n, double dispersion) {
  const double e = 0.1 / (n + 1.0);
  const double var = std::max(mu * (1.0 - mu), e * (1.0 - e));
  return std::sqrt(std::max(1.0, dispersion) * var / n);
}

constexpr double kZ95 = 1.959963984540054;  // the DEM intervals' two-sided 95 % quantile

enum class Kind {
  kOverall,
  kSegment,
  kAttempt,
  kProbe,
  kAttemptRate,
  kLandingP,
  kCrossingP,
  kLandingRate,
  kCrossingRate
};

/// Whether an observation's weight is binomial (and so recomputed at the model's proportion), rather than
/// the DEM interval's own.
bool binomial(Kind k) {
  return k == Kind::kOverall || k == Kind::kSegment || k == Kind::kAttempt || k == Kind::kProbe;
}

struct Observation {
  std::size_t design;
  Kind kind;
  std::size_t cls;  // index into the design's feed classes (the prediction's classes)
  std::size_t segment;
  double observed;
  double trials;  // particles fed (or attempts): the binomial n
  double dispersion;
  double sigma;
};

/// Index of the feed class with diameter d (relative tolerance 1e-6: diameters come from mm in text).
std::size_t feed_index(const DesignData& dd, double d) {
  for (std::size_t i = 0; i < dd.feed.classes.size(); ++i)
    if (std::abs(dd.feed.classes[i].diameter - d) <= 1e-6 * d) return i;
  throw core::InputError("data " + dd.source + " (" + dd.name + ")", std::to_string(d * 1e3) + " mm",
                         "a size class that is in the design's feed");
}

struct Problem {
  const ModelEntry& model;
  std::vector<const DesignData*> designs;
  std::vector<Observation> obs;
  /// The model's own error on a passed fraction, as a variance added to every overall passing's binomial
  /// one (FitOptions::model_error; 0: the binomial weights alone).
  double model_error_var = 0;

  Problem(const ModelEntry& m, std::vector<const DesignData*> ds, const FitTerms& terms)
      : model(m), designs(std::move(ds)) {
    for (std::size_t j = 0; j < designs.size(); ++j) {
      const DesignData& dd = *designs[j];
      for (const auto& c : dd.observed.classes) {
        if (!(core::binomial_trials(c) > 0)) continue;  // no counts, no weight
        const std::size_t i = feed_index(dd, c.diameter);
        if (terms.overall)
          obs.push_back({j, Kind::kOverall, i, 0, c.fraction_passing, core::binomial_trials(c), c.dispersion,
                         binomial_sigma(c.fraction_passing, core::binomial_trials(c), c.dispersion)});
        if (terms.along_deck && c.along_deck_fraction.size() == static_cast<std::size_t>(dd.segments)) {
          for (std::size_t s = 0; s < c.along_deck_fraction.size(); ++s) {
            const double f = c.along_deck_fraction[s];
            obs.push_back({j, Kind::kSegment, i, s, f, core::binomial_trials(c), c.dispersion,
                           binomial_sigma(f, core::binomial_trials(c), c.dispersion)});
          }
        }
      }
      // Probe points always enter: they are what a probe result is given for.
      for (std::size_t q = 0; q < dd.probe.size(); ++q) {
        const auto& a = dd.probe[q];
        if (!(a.attempts > 0)) continue;
        const double f = a.passes / a.attempts;
        obs.push_back({j, Kind::kProbe, q, 0, f, a.attempts, a.dispersion,
                       binomial_sigma(f, a.attempts, a.dispersion)});
      }
      if (terms.p_attempt) {
        for (const auto& a : dd.attempts) {
          if (!(a.attempts > 0)) continue;
          const double f = a.passes / a.attempts;
          obs.push_back({j, Kind::kAttempt, feed_index(dd, a.diameter), 0, f, a.attempts, a.dispersion,
                         binomial_sigma(f, a.attempts, a.dispersion)});
        }
      }
      // Attempts per metre on the log scale, where their interval is symmetric: the residual is
      // ln(model / observed) over the interval's half-width in ln over z (not reweighted: the interval is
      // the data's own).
      if (terms.attempts_per_m) {
        for (const auto& a : dd.attempt_rates)
          obs.push_back({j, Kind::kAttemptRate, feed_index(dd, a.diameter), 0, std::log(a.rate), 0, 1,
                         std::log(a.ci_high / a.ci_low) / (2 * kZ95)});
      }
      // Each kind's p on its own scale with the interval's half-width over z as its sigma (the interval
      // is clustered by particle, so it carries the dispersion), each kind's rate as attempts per metre.
      if (terms.attempt_kinds) {
        for (const auto& a : dd.attempt_kinds) {
          const std::size_t i = feed_index(dd, a.diameter);
          auto p_obs = [&](Kind kind, const Estimate& e) {
            obs.push_back({j, kind, i, 0, e.value, 0, 1, (e.ci_high - e.ci_low) / (2 * kZ95)});
          };
          auto rate_obs = [&](Kind kind, const Estimate& e) {
            obs.push_back(
                {j, kind, i, 0, std::log(e.value), 0, 1, std::log(e.ci_high / e.ci_low) / (2 * kZ95)});
          };
          if (a.has_p_landing) p_obs(Kind::kLandingP, a.p_landing);
          if (a.has_p_crossing) p_obs(Kind::kCrossingP, a.p_crossing);
          if (a.has_landings_per_m) rate_obs(Kind::kLandingRate, a.landings_per_m);
          if (a.has_crossings_per_m) rate_obs(Kind::kCrossingRate, a.crossings_per_m);
        }
      }
    }
  }

  /// The model's value of every observation at theta.
  void model_values(std::span<const double> theta, std::vector<double>& v) const {
    v.resize(obs.size());
    std::size_t next = 0;
    for (std::size_t j = 0; j < designs.size(); ++j) {
      const DesignData& dd = *designs[j];
      // Observations are grouped by design, so one prediction serves all of a design's residuals (a
      // probe-only design needs none).
      if (next >= obs.size() || obs[next].design != j) continue;
      const auto pred = dd.observed.classes.empty() ? core::PassingResult{}
                                                    : model.predict(dd.design, dd.feed, theta, dd.segments);
      std::vector<double> rates;  // the model's attempts per metre, when an observation asks for them
      std::optional<AttemptKindPrediction> kinds;  // and its attempts by kind
      auto by_kind = [&]() -> const AttemptKindPrediction& {
        if (!kinds) kinds = model.attempt_kinds(dd.design, dd.feed, theta, dd.segments);
        return *kinds;
      };
      auto log_rate = [](double x) { return std::log(std::max(x, 1e-300)); };
      for (; next < obs.size() && obs[next].design == j; ++next) {
        const auto& o = obs[next];
        switch (o.kind) {
          case Kind::kOverall:
            v[next] = pred.classes[o.cls].fraction_passing;
            break;
          case Kind::kSegment:
            v[next] = pred.classes[o.cls].along_deck_fraction[o.segment];
            break;
          case Kind::kAttempt:
            // A model that tells the kinds apart gives p per attempt as the run measures it, passes over
            // attempts of both kinds along the deck (with its frailty); the others, their law's p.
            v[next] = model.attempt_kinds
                          ? mean_p_per_attempt(by_kind(), o.cls)
                          : model.probability(dd.design, dd.feed.classes[o.cls].diameter, theta);
            break;
          case Kind::kProbe:
            v[next] = model.single_particle(dd.design, dd.probe[o.cls].diameter, theta);
            break;
          case Kind::kAttemptRate:
            if (rates.empty()) rates = model.attempts_per_m(dd.design, dd.feed, theta, dd.segments);
            v[next] = log_rate(rates[o.cls]);
            break;
          case Kind::kLandingP:
            v[next] = by_kind().p_landing[o.cls];
            break;
          case Kind::kCrossingP:
            v[next] = by_kind().p_crossing[o.cls];
            break;
          case Kind::kLandingRate:
            v[next] = log_rate(by_kind().landings_per_m[o.cls]);
            break;
          case Kind::kCrossingRate:
            v[next] = log_rate(by_kind().crossings_per_m[o.cls]);
            break;
        }
      }
    }
  }

  void residuals(std::span<const double> theta, std::vector<double>& r) const {
    model_values(theta, r);
    for (std::size_t i = 0; i < obs.size(); ++i) r[i] = (r[i] - obs[i].observed) / obs[i].sigma;
  }

  /// Binomial weights from the model's proportions at theta instead of the observed ones. Weights from
  /// observed proportions (Neyman's chi-square) favour cells that happen to come out low, which biases
  /// the fit wherever counts are small (the tail segments of the along-deck distribution); iterating
  /// fits with weights from the previous fit converges to the binomial maximum-likelihood estimate.
  void reweight(std::span<const double> theta) {
    std::vector<double> v;
    model_values(theta, v);
    for (std::size_t i = 0; i < obs.size(); ++i)
      if (binomial(obs[i].kind))
        obs[i].sigma = model_binomial_sigma(std::clamp(v[i], 0.0, 1.0), obs[i].trials, obs[i].dispersion);
    if (model_error_var > 0)
      for (auto& o : obs)
        if (o.kind == Kind::kOverall) o.sigma = std::sqrt(o.sigma * o.sigma + model_error_var);
  }

  /// The model error's variance s^2 at theta by the method of moments: the s^2 >= 0 at which the overall
  /// passings' sum of (observed - model)^2 / (binomial variance + s^2) equals their count less their share
  /// of the k parameters (0 where the binomial variances alone explain the residuals). Sets the weights.
  void estimate_model_error(std::span<const double> theta, std::size_t k) {
    model_error_var = 0;
    reweight(theta);  // binomial at the model
    std::vector<double> v;
    model_values(theta, v);
    std::vector<double> r2, var;
    for (std::size_t i = 0; i < obs.size(); ++i)
      if (obs[i].kind == Kind::kOverall) {
        r2.push_back((v[i] - obs[i].observed) * (v[i] - obs[i].observed));
        var.push_back(obs[i].sigma * obs[i].sigma);
      }
    const double n = static_cast<double>(r2.size());
    const double dof = n - static_cast<double>(k) * n / static_cast<double>(obs.size());
    auto excess = [&](double s2) {
      double q = 0;
      for (std::size_t i = 0; i < r2.size(); ++i) q += r2[i] / (var[i] + s2);
      return q - dof;
    };
    if (!(dof > 0) || excess(0.0) <= 0) return;
    double lo = 0, hi = 1;  // a passed fraction's variance is at most 1/4
    for (int it = 0; it < 100; ++it) (excess(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
    model_error_var = hi;
    reweight(theta);
  }
};

/// Weighted least squares with iterated binomial weights: a first (global, unless told otherwise) fit with
/// weights from the data, then local refits with weights from the model until the parameters settle.
Solution solve_reweighted(Problem& problem, std::span<const Bound> bounds, std::span<const double> start,
                          const SolverOptions& options, bool model_error = false) {
  const ResidualFn rf = [&problem](std::span<const double> t, std::vector<double>& r) {
    problem.residuals(t, r);
  };
  Solution sol = solve(bounds, rf, start, options);
  if (model_error) {
    // The binomial weights' fit gives the first estimate of the model's error; the search is run again
    // (globally, where it was) under the weights it gives, whose optimum can lie in another basin.
    problem.estimate_model_error(sol.theta, bounds.size());
    Solution again = solve(bounds, rf, sol.theta, options);
    again.evaluations += sol.evaluations;
    sol = std::move(again);
  }
  SolverOptions local = options;
  local.global = GlobalAlgorithm::kNone;
  // Three to five reweightings reach a relative change of 1e-6 on these problems; 8 bounds the cost.
  for (int it = 0; it < 8; ++it) {
    if (model_error)
      problem.estimate_model_error(sol.theta, bounds.size());
    else
      problem.reweight(sol.theta);
    Solution next = solve(bounds, rf, sol.theta, local);
    next.evaluations += sol.evaluations;
    double change = 0;
    for (std::size_t k = 0; k < bounds.size(); ++k)
      change = std::max(change, std::abs(next.theta[k] - sol.theta[k]) / (bounds[k].upper - bounds[k].lower));
    sol = std::move(next);
    if (change < 1e-7) break;
  }
  return sol;
}

std::vector<Bound> bounds_of(const ModelEntry& m) {
  std::vector<Bound> b;
  for (const auto& p : m.parameters) b.push_back({p.lower, p.upper, p.log_scale});
  return b;
}

// Two data sets of one design (seeds or repeats of one run): the same name, deck, operation and feed rate
// and classes. A case varied under one deck name (another feed rate, say) is another design.
bool replicates(const DesignData& a, const DesignData& b) {
  return a.name == b.name && a.design == b.design && a.feed.mass_rate_kg_s == b.feed.mass_rate_kg_s &&
         a.feed.diameters() == b.feed.diameters();
}

double rmse_pp(const std::vector<ClassComparison>& cc) {
  double s = 0;
  for (const auto& c : cc)
    s += (c.predicted_percent - c.observed_percent) * (c.predicted_percent - c.observed_percent);
  return cc.empty() ? std::numeric_limits<double>::quiet_NaN() : std::sqrt(s / cc.size());
}

}  // namespace

std::vector<ClassComparison> compare(const ModelEntry& model, std::span<const double> theta,
                                     const DesignData& dd) {
  const auto pred = model.predict(dd.design, dd.feed, theta, dd.segments);
  std::vector<ClassComparison> out;
  for (const auto& c : dd.observed.classes) {
    if (!(core::binomial_trials(c) > 0)) continue;
    const std::size_t i = feed_index(dd, c.diameter);
    out.push_back({c.diameter, 100.0 * c.fraction_passing, 100.0 * pred.classes[i].fraction_passing});
  }
  return out;
}

FitResult fit_model(const ModelEntry& model, const std::vector<DesignData>& data, const FitOptions& options) {
  if (data.empty()) throw core::InputError("inputs", "(none)", "at least one run file or CSV design");
  for (const auto& d : data)
    if (!d.probe.empty() && !model.single_particle)
      throw core::InputError("probe data (" + d.source + ")", model.name,
                             "a model with a probability per attempt (not kinetic)");
  if (options.terms.p_attempt && !model.probability)
    throw core::InputError("--p-attempt", model.name, "a model with a probability per attempt (not kinetic)");
  if (options.terms.attempts_per_m && !model.attempts_per_m)
    throw core::InputError(
        "--attempts-per-m", model.name,
        "a model whose attempts are the DEM's landings (shape-conveyed, the -constant models)");
  if (options.terms.attempt_kinds && !model.attempt_kinds)
    throw core::InputError("--attempt-kinds", model.name,
                           "a model that tells landings from crossings (shape-conveyed)");
  if (!options.terms.overall && !options.terms.along_deck && !options.terms.p_attempt &&
      !options.terms.attempts_per_m && !options.terms.attempt_kinds)
    throw core::InputError("fit terms", "(none)",
                           "at least one of overall, along-deck, p-attempt, attempts-per-m, attempt-kinds");
  std::vector<const DesignData*> all;
  for (const auto& d : data) all.push_back(&d);
  Problem problem(model, all, options.terms);
  const std::size_t k = model.parameters.size();
  if (problem.obs.size() <= k) {
    throw core::InputError("data points", std::to_string(problem.obs.size()),
                           "more than the " + std::to_string(k) + " parameters of " + model.name);
  }
  const auto bounds = bounds_of(model);
  const ResidualFn rf = [&problem](std::span<const double> t, std::vector<double>& r) {
    problem.residuals(t, r);
  };
  const auto start = model.defaults();
  const Solution sol = solve_reweighted(problem, bounds, start, options.solver, options.model_error);
  const Uncertainty unc = estimate_uncertainty(bounds, rf, sol.theta);

  FitResult res;
  res.model = model.name;
  res.terms = options.terms;
  res.confidence = options.confidence;
  res.chi2 = sol.ssr;
  res.n_points = unc.informative_points;
  res.dof = unc.dof;
  res.residual_variance = unc.residual_variance;
  if (options.model_error) res.model_error = std::sqrt(problem.model_error_var);
  res.identifiable = unc.identifiable;
  res.evaluations = sol.evaluations;
  res.local_algorithm = sol.local_algorithm;
  res.working_covariance = unc.working_covariance;
  res.domain = fit_domain(model, sol.theta, data);
  const double t = t_multiplier(options.confidence, unc.dof);
  for (std::size_t j = 0; j < k; ++j) {
    ParameterEstimate e;
    e.descriptor = model.parameters[j];
    e.value = sol.theta[j];
    e.std_error = unc.std_error[j];
    if (e.descriptor.log_scale) {
      // A rate known to +-x % has an interval symmetric in ln(rate): it never crosses zero.
      e.ci_low = e.value * std::exp(-t * unc.working_std_error[j]);
      e.ci_high = e.value * std::exp(t * unc.working_std_error[j]);
    } else {
      e.ci_low = e.value - t * e.std_error;
      e.ci_high = e.value + t * e.std_error;
    }
    res.parameters.push_back(e);
  }
  // R^2 and RMSE on fraction passing per class, the quantity a user compares, whatever the terms.
  double ss_res = 0, sum = 0, sum2 = 0;
  int n = 0;
  for (const auto& dd : data) {
    auto cc = compare(model, sol.theta, dd);
    for (const auto& c : cc) {
      const double o = c.observed_percent / 100.0, p = c.predicted_percent / 100.0;
      ss_res += (p - o) * (p - o);
      sum += o;
      sum2 += o * o;
      ++n;
    }
    res.fitted.push_back(std::move(cc));
  }
  const double ss_tot = sum2 - sum * sum / std::max(n, 1);
  res.r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : std::numeric_limits<double>::quiet_NaN();
  res.rmse = n > 0 ? std::sqrt(ss_res / n) : std::numeric_limits<double>::quiet_NaN();
  // Gaussian likelihood with the residual scale estimated (the same s^2 the covariance uses), so AIC
  // compares models fitted to the same points.
  const double np = static_cast<double>(res.n_points);
  res.aic = np * std::log(std::max(res.chi2, 1e-300) / np) + 2.0 * static_cast<double>(k);

  if (options.leave_one_out && data.size() >= 2) {
    // Warm start from the joint optimum with the local polish only: dropping one design of several moves
    // the optimum little, and a full global search per fold would multiply the cost by the design count.
    SolverOptions local = options.solver;
    local.global = GlobalAlgorithm::kNone;
    // A design is held out with all its data sets (its seeds and repeats): with a replicate left in, the
    // held-out design would be predicted from its own twin. One refit per design; each data set keeps
    // its own entry (the discrepancy and the fit file read one per data set).
    std::map<std::size_t, std::vector<double>> refit;  // by the first data set of each design
    for (std::size_t hold = 0; hold < data.size(); ++hold) {
      if (data[hold].observed.classes.empty()) continue;  // probe-only: no passing to predict
      LeaveOneOut loo;
      loo.design = data[hold].name;
      std::size_t first = 0;
      while (!replicates(data[first], data[hold])) ++first;
      auto it = refit.find(first);
      if (it == refit.end()) {
        std::vector<const DesignData*> rest;
        for (const auto& d : data)
          if (!replicates(d, data[hold])) rest.push_back(&d);
        Problem sub(model, rest, options.terms);
        std::vector<double> theta;
        // Too few points left to refit: no honest out-of-sample figure exists for this design.
        if (sub.obs.size() > k)
          theta = solve_reweighted(sub, bounds, sol.theta, local, options.model_error).theta;
        it = refit.emplace(first, std::move(theta)).first;
      }
      if (it->second.empty()) {
        loo.rmse_percentage_points = std::numeric_limits<double>::quiet_NaN();
        res.leave_one_out.push_back(std::move(loo));
        continue;
      }
      loo.parameters = it->second;
      loo.classes = compare(model, loo.parameters, data[hold]);
      loo.rmse_percentage_points = rmse_pp(loo.classes);
      res.leave_one_out.push_back(std::move(loo));
    }
    if (options.discrepancy) res.discrepancy = fit_discrepancy(res, data);
  }
  return res;
}

}  // namespace sift::calibration
