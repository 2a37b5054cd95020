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
  double fraction_passing = 0.0;            // passed / fed (0..1)
  std::vector<double> along_deck_fraction;  // passed fraction of the class's feed per deck segment
};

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
