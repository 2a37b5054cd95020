#include "sift/calibration/bands.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sift/process_models/partition.hpp"

namespace sift::calibration {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Everything a band is put on, flattened: per class the passing and its segments, then d50, Ep, I.
std::vector<double> outputs(const core::PassingResult& p) {
  std::vector<double> v;
  for (const auto& c : p.classes) {
    v.push_back(c.fraction_passing);
    v.insert(v.end(), c.along_deck_fraction.begin(), c.along_deck_fraction.end());
  }
  std::vector<double> d;
  for (const auto& c : p.classes) d.push_back(c.diameter);
  const auto e = p.partition_to_oversize();
  const auto s = process_models::summarize_partition(d, e);
  v.push_back(s.d50);
  v.push_back(s.ep);
  v.push_back(s.imperfection);
  return v;
}

// Fractions are propagated as logits. Within 1e-12 of 0 or 1 a fraction is taken as exact (a class that
// cannot pass, or passes whole, by the model's structure): its band is the point.
constexpr double kEdge = 1e-12;
double logit(double f) {
  return std::log(f / (1 - f));
}
double logistic(double x) {
  return 1 / (1 + std::exp(-x));
}

}  // namespace

PredictionBands predict_with_bands(const process_models::ModelEntry& model, std::span<const double> theta,
                                   const ParameterCovariance& cov, const core::ScreenDesign& design,
                                   const core::Feed& feed, int segments) {
  PredictionBands b;
  b.prediction = model.predict(design, feed, theta, segments);
  const std::vector<double> y0 = outputs(b.prediction);
  const std::size_t k = theta.size(), m = y0.size(), n_frac = m - 3;
  bool usable = cov.working.size() == k * k && k > 0 && std::isfinite(cov.t);
  for (double c : cov.working) usable = usable && std::isfinite(c);

  // Transformed outputs: logits of the fractions, the partition figures as they are.
  auto transform = [&](std::vector<double> y) {
    for (std::size_t i = 0; i < n_frac; ++i) y[i] = (y[i] > kEdge && y[i] < 1 - kEdge) ? logit(y[i]) : kNaN;
    return y;
  };
  std::vector<double> sd(m, 0.0);
  if (usable) {
    // Jacobian of the transformed outputs in the working coordinates, by central differences of step
    // 1e-4 (of ln theta, or of the parameter's range): small against the parameters' standard errors,
    // large against the rounding of a prediction.
    std::vector<std::vector<double>> jac(k, std::vector<double>(m, 0.0));
    for (std::size_t j = 0; j < k; ++j) {
      const auto& pd = model.parameters[j];
      std::vector<double> tp(theta.begin(), theta.end()), tm = tp;
      double h;
      if (pd.log_scale) {
        h = 1e-4;
        tp[j] = theta[j] * std::exp(h);
        tm[j] = theta[j] * std::exp(-h);
      } else {
        h = 1e-4 * (pd.upper - pd.lower);
        tp[j] = theta[j] + h;
        tm[j] = theta[j] - h;
      }
      const auto yp = transform(outputs(model.predict(design, feed, tp, segments)));
      const auto ym = transform(outputs(model.predict(design, feed, tm, segments)));
      for (std::size_t i = 0; i < m; ++i) jac[j][i] = (yp[i] - ym[i]) / (2 * h);
    }
    for (std::size_t i = 0; i < m; ++i) {
      double v = 0;
      for (std::size_t a = 0; a < k; ++a)
        for (std::size_t c = 0; c < k; ++c) v += jac[a][i] * cov.working[a * k + c] * jac[c][i];
      sd[i] = v > 0 ? std::sqrt(v) : (std::isfinite(v) ? 0.0 : kNaN);
    }
    b.has_bands = true;
  }
  auto band = [&](std::size_t i) {
    Band out{y0[i], y0[i], y0[i]};
    if (!b.has_bands) return out;
    if (i < n_frac) {
      const double f = y0[i];
      if (!(f > kEdge && f < 1 - kEdge)) return out;  // structural 0 or 1
      if (!std::isfinite(sd[i])) return Band{f, kNaN, kNaN};
      const double x = logit(f);
      return Band{f, logistic(x - cov.t * sd[i]), logistic(x + cov.t * sd[i])};
    }
    if (!std::isfinite(y0[i]) || !std::isfinite(sd[i])) return Band{y0[i], kNaN, kNaN};
    return Band{y0[i], y0[i] - cov.t * sd[i], y0[i] + cov.t * sd[i]};
  };
  std::size_t i = 0;
  for (const auto& c : b.prediction.classes) {
    ClassBands cb;
    cb.passing = band(i++);
    for (std::size_t s = 0; s < c.along_deck_fraction.size(); ++s) cb.along_deck.push_back(band(i++));
    b.classes.push_back(std::move(cb));
  }
  b.d50 = band(i++);
  b.ep = band(i++);
  b.imperfection = band(i++);
  return b;
}

}  // namespace sift::calibration
