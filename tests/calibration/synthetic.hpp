#pragma once
// Synthetic observations for calibration tests: the reference paper's constant-open-area aperture-shape
// series, passings drawn from a model with known parameters with binomial (multinomial along the deck)
// counting noise, as a DEM run or a lab test would give.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "sift/calibration/data_set.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/registry.hpp"

namespace sift::testing {

/// Eight classes with equal particle counts, so mass fractions proportional to d^3: the feed a CSV of
/// equal counts per class implies (core::parse_measured_csv infers fractions the same way).
inline core::Feed feed8() {
  core::Feed f;
  double sum = 0;
  for (double d : {1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 3.5, 4.0}) {
    f.classes.push_back({d * 1e-3, d * d * d});
    sum += d * d * d;
  }
  for (auto& c : f.classes) c.mass_fraction /= sum;
  return f;
}

/// Seven designs: the 3.5 mm square base, and slots 1.5x, 2x and 3x longer along the flow (a_y) and across
/// it (a_x), the other side kept at 3.5 mm and the open area kept by the bar (as the paper does).
inline std::vector<core::ScreenDesign> shape_series() {
  std::vector<core::ScreenDesign> out;
  const core::ScreenDesign base;
  const double oa = base.open_area();
  out.push_back(base);
  out.back().name = "square";
  for (double f : {1.5, 2.0, 3.0}) {
    core::ScreenDesign along = base;
    along.aperture_y = f * base.aperture_y;
    along.bar_y = core::bar_for_open_area(along.aperture_y, base.pitch_x(), base.aperture_x, oa);
    along.name = "along-" + std::to_string(f).substr(0, 3);
    out.push_back(along);
    core::ScreenDesign across = base;
    across.aperture_x = f * base.aperture_x;
    across.bar_x = core::bar_for_open_area(across.aperture_x, base.pitch_y(), base.aperture_y, oa);
    across.name = "across-" + std::to_string(f).substr(0, 3);
    out.push_back(across);
  }
  return out;
}

/// A design and the feed it is run with.
struct Operated {
  core::ScreenDesign design;
  core::Feed feed;
};

/// Four decks (the 3.5 mm square, 3.5 x 7 mm slots along and across the flow, a 5.5 mm square) each run
/// at `per_deck` operating points drawn uniformly over the operating-space study's box (feed 0.5-3 x
/// 2.31 kg/s/m, normal throw number 1.1-4, 15-30 Hz, stroke 30-60 deg, incline 5-25 deg), the feed8
/// classes at that rate: designs run differently, as a model of the operating variables needs.
inline std::vector<Operated> operating_series(int per_deck, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double deg = 3.14159265358979323846 / 180.0;
  std::vector<core::ScreenDesign> decks(4);
  decks[1].aperture_y = 7e-3;
  decks[2].aperture_x = 7e-3;
  decks[3].aperture_x = decks[3].aperture_y = 5.5e-3;
  const char* names[] = {"sq3p5", "ay7", "ax7", "sq5p5"};
  std::vector<Operated> out;
  for (std::size_t k = 0; k < decks.size(); ++k)
    for (int j = 0; j < per_deck; ++j) {
      Operated o{decks[k], feed8()};
      auto& s = o.design;
      s.name = std::string(names[k]) + "-" + std::to_string(j);
      const double q = 2.31 * (0.5 + 2.5 * u(rng)), throw_number = 1.1 + 2.9 * u(rng);
      s.frequency_hz = 15 + 15 * u(rng);
      s.vibration_angle_rad = (30 + 30 * u(rng)) * deg;
      s.incline_rad = (5 + 20 * u(rng)) * deg;
      const double w = 2 * 3.14159265358979323846 * s.frequency_hz;
      s.amplitude = throw_number * 9.81 * std::cos(s.incline_rad) / (w * w * std::sin(s.vibration_angle_rad));
      o.feed.mass_rate_kg_s = q * s.width;
      out.push_back(o);
    }
  return out;
}

/// Draw observations of each operated design from `model` at `theta`, `fed` particles per class.
inline std::vector<calibration::DesignData> synthesize(const process_models::ModelEntry& model,
                                                       const std::vector<double>& theta,
                                                       const std::vector<Operated>& designs, double fed,
                                                       int segments, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<calibration::DesignData> out;
  for (const auto& [s, feed] : designs) {
    calibration::DesignData dd;
    dd.name = s.name;
    dd.source = "synthetic";
    dd.design = s;
    dd.feed = feed;
    dd.segments = segments;
    const auto truth = model.predict(s, feed, theta, segments);
    dd.observed.design = s;
    for (const auto& c : truth.classes) {
      core::ClassPassing o;
      o.diameter = c.diameter;
      o.fed_count = fed;
      // Multinomial over the segments and "not passed", drawn as a chain of conditional binomials.
      double left = fed, mass_left = 1.0, passed = 0;
      for (double f : c.along_deck_fraction) {
        const double q = mass_left > 0 ? std::min(1.0, std::max(0.0, f / mass_left)) : 0.0;
        std::binomial_distribution<long long> b(static_cast<long long>(left), q);
        const double k = static_cast<double>(b(rng));
        o.along_deck_fraction.push_back(k / fed);
        passed += k;
        left -= k;
        mass_left -= f;
      }
      o.passed_count = passed;
      o.fraction_passing = passed / fed;
      dd.observed.classes.push_back(o);
    }
    out.push_back(std::move(dd));
  }
  return out;
}

/// The same for designs all run with feed8() (no feed rate: the models of apertures alone).
inline std::vector<calibration::DesignData> synthesize(const process_models::ModelEntry& model,
                                                       const std::vector<double>& theta,
                                                       const std::vector<core::ScreenDesign>& designs,
                                                       double fed, int segments, unsigned seed) {
  std::vector<Operated> operated;
  for (const auto& s : designs) operated.push_back({s, feed8()});
  return synthesize(model, theta, operated, fed, segments, seed);
}

}  // namespace sift::testing
