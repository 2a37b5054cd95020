#include "sift/process_models/screen_models.hpp"

#include <algorithm>
#include <cmath>

#include "invert_concave.hpp"
#include "sift/core/errors.hpp"

namespace sift::process_models {
namespace {

using detail::invert_concave;

}  // namespace

void check_model_input(const core::ScreenDesign& design, const core::Feed& feed, int segments) {
  if (feed.classes.empty()) throw core::InputError("feed.classes", "(none)", "at least one size class");
  double wsum = 0.0;
  for (std::size_t i = 0; i < feed.classes.size(); ++i) {
    const double d = feed.classes[i].diameter, w = feed.classes[i].mass_fraction;
    if (!(d > 0.0) || !std::isfinite(d))
      throw core::InputError("feed.diameters[" + std::to_string(i) + "]", std::to_string(d), "> 0 m");
    if (!(w >= 0.0) || !std::isfinite(w))
      throw core::InputError("feed.mass_fractions[" + std::to_string(i) + "]", std::to_string(w), ">= 0");
    wsum += w;
  }
  // Bed-depth and kinetic models weigh classes by their feed share: an all-zero feed has no bed.
  if (!(wsum > 0.0)) throw core::InputError("feed.mass_fractions", "(sum 0)", "a positive sum");
  if (segments < 1) throw core::InputError("segments", std::to_string(segments), ">= 1");
  if (!(design.aperture_x > 0 && design.aperture_y > 0 && design.bar_x >= 0 && design.bar_y >= 0 &&
        design.length > 0)) {
    throw core::InputError("design " + design.name, "(apertures, bars, length)",
                           "apertures and length > 0, bars >= 0");
  }
}

DeckGrid deck_grid(const core::ScreenDesign& design, const core::Feed& feed, int segments) {
  DeckGrid g;
  g.boundary.resize(static_cast<std::size_t>(segments) + 1);
  g.travelled.resize(g.boundary.size());
  const double y_feed = std::clamp(feed.zone_start + 0.5 * feed.zone_length, 0.0, design.length);
  for (int k = 0; k <= segments; ++k) {
    const double y = design.length * k / segments;
    g.boundary[k] = y;
    g.travelled[k] = std::max(0.0, y - y_feed);
  }
  return g;
}

core::PassingResult assemble_result(const core::ScreenDesign& design, const core::Feed& feed, int segments,
                                    std::span<const double> cumulative) {
  core::PassingResult r;
  r.design = design;
  const std::size_t nb = static_cast<std::size_t>(segments) + 1;
  r.classes.resize(feed.classes.size());
  for (std::size_t i = 0; i < feed.classes.size(); ++i) {
    auto& c = r.classes[i];
    c.diameter = feed.classes[i].diameter;
    const double* row = cumulative.data() + i * nb;
    c.fraction_passing = row[nb - 1];
    c.along_deck_fraction.resize(static_cast<std::size_t>(segments));
    for (int k = 0; k < segments; ++k) c.along_deck_fraction[k] = row[k + 1] - row[k];
  }
  return r;
}

std::vector<ParameterDescriptor> FerraraPreti::parameters() {
  return {
      {"rate_per_m", "1/m", 1.0, 3000.0, 150.0,
       "kappa: passage rate per metre per unit probability (attempts per metre of a free particle)", true},
      {"exponent", "-", 0.2, 6.0, 1.0, "exponent n of the probability law OA [(1 - d/a_x)(1 - d/a_y)]^n",
       false},
      {"critical_load", "-", 0.01, 1.0, 0.3,
       "phi: load (fraction of the feed on the deck) below which the bed is separated", false}};
}

core::PassingResult FerraraPreti::predict(const core::ScreenDesign& design, const core::Feed& feed,
                                          std::span<const double> params, int segments) {
  check_model_input(design, feed, segments);
  const double kappa = params[0], phi = params[2];
  const std::size_t nc = feed.classes.size();
  std::vector<double> c(nc), w(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    c[i] = kappa * ExponentProbability::probability(design, feed.classes[i].diameter, params.subspan(1, 1));
    w[i] = feed.classes[i].mass_fraction;
  }
  // With tau the "separated-equivalent" distance (x_i = exp(-c_i tau)), dy/dtau = max(m(tau), phi), where
  // m(tau) = sum w_i exp(-c_i tau) falls monotonically. Crowded: y(tau) = sum w_i (1 - e^{-c_i tau}) / c_i,
  // concave, up to tau* where m = phi; separated beyond: y = y* + phi (tau - tau*).
  auto load = [&](double t) {
    double m = 0.0;
    for (std::size_t i = 0; i < nc; ++i) m += w[i] * std::exp(-c[i] * t);
    return m;
  };
  auto y_crowded = [&](double t) {
    double y = 0.0;
    for (std::size_t i = 0; i < nc; ++i) y += w[i] * (c[i] > 0.0 ? -std::expm1(-c[i] * t) / c[i] : t);
    return y;
  };
  double tau_star = 0.0;  // where the crowded regime ends
  const double m_inf = [&] {
    double m = 0.0;
    for (std::size_t i = 0; i < nc; ++i) m += c[i] > 0.0 ? 0.0 : w[i];
    return m;
  }();
  if (load(0.0) <= phi) {
    tau_star = 0.0;
  } else if (m_inf >= phi) {
    tau_star = INFINITY;  // the unpassable coarse alone keep the bed crowded
  } else {
    // m is decreasing and convex in tau: Newton on m(tau) = phi from tau = 0 climbs monotonically.
    double t = 0.0;
    for (int it = 0; it < 100; ++it) {
      double m = 0.0, dm = 0.0;
      for (std::size_t i = 0; i < nc; ++i) {
        const double e = w[i] * std::exp(-c[i] * t);
        m += e;
        dm -= c[i] * e;
      }
      const double step = (m - phi) / -dm;
      t += step;
      if (std::abs(step) <= 1e-13 * (1.0 + t)) break;
    }
    tau_star = t;
  }
  const double y_star = std::isfinite(tau_star) ? y_crowded(tau_star) : INFINITY;
  const auto grid = deck_grid(design, feed, segments);
  const std::size_t nb = grid.travelled.size();
  std::vector<double> cumulative(nc * nb);
  double prev = 0.0;
  for (std::size_t k = 0; k < nb; ++k) {
    const double y = grid.travelled[k];
    double tau = 0.0;
    if (y >= y_star) {
      tau = tau_star + (y - y_star) / phi;
    } else if (y > 0.0) {
      // y(tau) <= sum(w) tau, so tau = y / sum(w) is below the root; the previous root is too.
      double wsum = 0.0;
      for (double x : w) wsum += x;
      tau = invert_concave(y_crowded, load, y, std::max(prev, y / wsum));
    }
    prev = tau;
    for (std::size_t i = 0; i < nc; ++i) cumulative[i * nb + k] = -std::expm1(-c[i] * tau);
  }
  return assemble_result(design, feed, segments, cumulative);
}

std::vector<ParameterDescriptor> SubasingheKelly::parameters() {
  return {{"passage_rate_per_m", "1/m", 1.0, 3000.0, 150.0,
           "kappa: passage rate of a particle at the deck per metre per unit geometric probability", true},
          {"stratification_rate_per_m", "1/m", 0.1, 1000.0, 20.0,
           "k_s: rate per metre at which a particle of size min(a) reaches the deck through the bed", true},
          {"stratification_size_exponent", "-", 0.0, 4.0, 1.0,
           "q in k_s (a_min / d)^q: how much faster finer particles percolate", false}};
}

double SubasingheKelly::passed_fraction(double k_s, double k_p, double y) {
  if (y <= 0.0 || k_p <= 0.0) return 0.0;
  // P = 1 - e^{-k_s y} - B with B = k_s (e^{-k_s y} - e^{-k_p y}) / (k_p - k_s), the deck-layer share.
  // B = k_s y e^{-k_p y} expm1(z)/z, z = (k_p - k_s) y, is the form that stays exact as k_p -> k_s.
  const double z = (k_p - k_s) * y;
  double b;
  if (std::abs(z) < 1e-8) {
    b = k_s * y * std::exp(-k_p * y) * (1.0 + 0.5 * z);
  } else {
    b = k_s * (std::exp(-k_s * y) - std::exp(-k_p * y)) / (k_p - k_s);
  }
  return std::clamp(-std::expm1(-k_s * y) - b, 0.0, 1.0);
}

core::PassingResult SubasingheKelly::predict(const core::ScreenDesign& design, const core::Feed& feed,
                                             std::span<const double> params, int segments) {
  check_model_input(design, feed, segments);
  const double kappa = params[0], ks0 = params[1], q = params[2];
  const double a_min = std::min(design.aperture_x, design.aperture_y);
  const auto grid = deck_grid(design, feed, segments);
  const std::size_t nc = feed.classes.size(), nb = grid.travelled.size();
  std::vector<double> cumulative(nc * nb);
  for (std::size_t i = 0; i < nc; ++i) {
    const double d = feed.classes[i].diameter;
    const double k_p = kappa * GeometricProbability::probability(design, d, {});
    const double k_s = ks0 * std::pow(a_min / d, q);
    for (std::size_t k = 0; k < nb; ++k)
      cumulative[i * nb + k] = passed_fraction(k_s, k_p, grid.travelled[k]);
  }
  return assemble_result(design, feed, segments, cumulative);
}

}  // namespace sift::process_models
