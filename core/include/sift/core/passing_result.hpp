#pragma once
// One vocabulary for passings, whatever produced them (DEM run, process model, measured CSV), so that
// model and data are directly comparable and the calibration can fit one to the other.
#include <string>
#include <vector>

#include "sift/core/screen_design.hpp"

namespace sift::core {

struct ClassPassing {
  double diameter = 0.0;  // m
  // Counts are what the binomial weights of a fit are made of. A model prediction has no counts (0).
  double fed_count = 0.0;
  double passed_count = 0.0;
  double fed_mass_kg = 0.0;
  double passed_mass_kg = 0.0;
  // DEM runs: the particles of the class that left the deck in the steady window, through an aperture
  // or over the end. The passing is the undersize share of them (what a screen's two product streams
  // show): at steady state it equals passed / fed, but unlike that ratio it never exceeds 1 when a window
  // catches the tail of earlier feed.
  double leaving_count = 0.0;
  double leaving_mass_kg = 0.0;
  double fraction_passing = 0.0;  // passed / leaving (DEM), passed / fed (measured), 0..1
  // Variance of fraction_passing over the binomial variance of its trials (>= 1; 1 = binomial): DEM runs
  // estimate it from the spread of the passing over time blocks of the window (core::compute_passing),
  // measured data may give it. Intervals and the calibration's weights use it.
  double dispersion = 1.0;
  std::vector<double> along_deck_fraction;  // passed share per deck segment, of the same total
};

/// The number of binomial trials behind fraction_passing: the leaving particles of a DEM run, or the
/// fed count of measured data.
inline double binomial_trials(const ClassPassing& c) {
  return c.leaving_count > 0 ? c.leaving_count : c.fed_count;
}

struct PassingResult {
  ScreenDesign design;
  std::vector<ClassPassing> classes;
  /// Partition to oversize for each class: 1 - fraction_passing (the reference stream is the oversize).
  std::vector<double> partition_to_oversize() const {
    std::vector<double> p;
    p.reserve(classes.size());
    for (const auto& c : classes) p.push_back(1.0 - c.fraction_passing);
    return p;
  }
};

}  // namespace sift::core
