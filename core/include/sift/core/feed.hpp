#pragma once
// What goes onto the deck: size classes with mass fractions, at a mass rate, over a feed zone.
#include <algorithm>
#include <limits>
#include <vector>

namespace sift::core {

struct SizeClass {
  double diameter = 0.0;       // m
  double mass_fraction = 0.0;  // of the feed mass, sums to 1 over classes

  bool operator==(const SizeClass&) const = default;
};

struct Feed {
  std::vector<SizeClass> classes;
  double mass_rate_kg_s = 0.0;
  double zone_start = 0.0;       // m along Y where particles are released
  double zone_length = 0.05;     // m along Y
  double drop_height = 0.02;     // m above the deck top at release
  double inlet_speed_m_s = 0.1;  // downward speed at release

  bool operator==(const Feed&) const = default;

  std::vector<double> diameters() const {
    std::vector<double> d;
    d.reserve(classes.size());
    for (const auto& c : classes) d.push_back(c.diameter);
    return d;
  }
};

/// Largest particle diameter of the feed (m); 0 without classes.
inline double largest_diameter(const Feed& feed) {
  double d = 0;
  for (const auto& c : feed.classes) d = std::max(d, c.diameter);
  return d;
}

/// Smallest particle diameter of the feed (m); infinity without classes.
inline double smallest_diameter(const Feed& feed) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& c : feed.classes) d = std::min(d, c.diameter);
  return d;
}

}  // namespace sift::core
