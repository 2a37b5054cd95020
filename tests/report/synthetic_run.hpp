#pragma once
// Synthetic DEM run files for the report tests, written through core::RunFileWriter: particles fed at a
// steady rate, each making attempts at the deck with a fixed probability per attempt (so the attempt
// number at passage is geometric by construction) at evenly spaced positions, passing at the attempt that
// succeeds or leaving over the end. The numbers are known, which is what the tests check against.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "../common/case_toml.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"

namespace sift::testing {

struct SyntheticDesign {
  std::string name;
  double aperture_x_mm = 3.5, aperture_y_mm = 3.5, bar_x_mm = 3.0, bar_y_mm = 3.0;
};

/// A case file for `d`: four classes 1.5, 2.0, 2.5 and 4.0 mm (the last cannot pass any of the designs
/// used), 300 mm deck, 6 segments, everything counted from t = 0.
inline std::string synthetic_case(const SyntheticDesign& d) {
  const double pitch = d.aperture_x_mm + d.bar_x_mm;
  std::string t = "[deck]\nname = \"" + d.name + "\"\naperture_x_mm = " + std::to_string(d.aperture_x_mm) +
                  "\naperture_y_mm = " + std::to_string(d.aperture_y_mm) +
                  "\nbar_x_mm = " + std::to_string(d.bar_x_mm) +
                  "\nbar_y_mm = " + std::to_string(d.bar_y_mm) +
                  "\nlength_mm = 300\nwidth_mm = " + std::to_string(10 * pitch) +
                  "\nthickness_mm = 1.0\nincline_deg = 15\n";
  t += R"()" + sift::test::kReferencePhysicsToml + R"([feed]
rate_kg_s = 0.1
diameters_mm = [1.5, 2.0, 2.5, 4.0]
mass_fractions = [0.25, 0.25, 0.25, 0.25]
zone_start_mm = 0
zone_length_mm = 20
[run]
end_time_s = 10.0
steady_from_s = 0.0
segments = 6
)";
  return t;
}

/// The probability per attempt the synthetic particles of diameter d (m) have on `c`'s deck: Gaudin's
/// geometric law times 0.8 (a DEM-like shortfall, so that a fitted model has something to find).
inline double synthetic_p(const core::Case& c, double d) {
  const auto& s = c.design;
  if (d >= std::min(s.aperture_x, s.aperture_y)) return 0.0;
  return 0.8 * (s.aperture_x - d) * (s.aperture_y - d) / (s.pitch_x() * s.pitch_y());
}

/// Writes a run of `per_class` particles per class to `path`; attempts every 10 mm of travel from the
/// centre of the feed zone, so a particle that has not passed after the deck's length leaves as oversize.
inline core::Case write_synthetic_run(const std::string& path, const SyntheticDesign& design, int per_class,
                                      unsigned seed) {
  const core::Case c = core::parse_case(synthetic_case(design), path);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<core::FeedEvent> feed;
  std::vector<core::AttemptEvent> attempts;
  std::vector<core::OutflowEvent> outflow;
  std::vector<core::ClassSummary> summary(c.feed.classes.size());
  const double y_feed = c.feed.zone_start + 0.5 * c.feed.zone_length, spacing = 0.01;
  const int max_attempts = static_cast<int>((c.design.length - y_feed) / spacing);
  std::uint64_t id = 0;
  for (int j = 0; j < per_class; ++j) {
    for (std::size_t i = 0; i < c.feed.classes.size(); ++i) {
      const double d = c.feed.classes[i].diameter, mass = c.material.sphere_mass(d), p = synthetic_p(c, d);
      const double t0 = 1e-3 * static_cast<double>(id);
      const auto cls = static_cast<std::int32_t>(i);
      feed.push_back({t0, id, cls, y_feed, mass});
      int k = 1;
      bool passed = false;
      for (; k <= max_attempts; ++k) {
        passed = u(rng) < p;
        core::AttemptEvent a;
        a.time_s = t0 + 0.01 * k;
        a.particle = id;
        a.size_class = cls;
        a.y = y_feed + spacing * k;
        a.normal_speed = 0.2;
        a.tangential_speed = 0.3;
        a.attempt_number = k;
        a.outcome = passed ? core::AttemptOutcome::kPass : core::AttemptOutcome::kFailure;
        attempts.push_back(a);
        if (passed) break;
      }
      auto& s = summary[i];
      s.diameter = d;
      ++s.fed_count;
      s.fed_mass_kg += mass;
      core::OutflowEvent o;
      o.time_s = t0 + 0.01 * k + 1e-4;
      o.particle = id;
      o.size_class = cls;
      o.y = passed ? y_feed + spacing * k : c.design.length;
      o.mass_kg = mass;
      o.fed_time_s = t0;
      o.attempts = passed ? k : max_attempts;
      o.kind = passed ? core::OutflowKind::kUndersize : core::OutflowKind::kOversize;
      outflow.push_back(o);
      if (passed) {
        ++s.undersize_count;
        s.undersize_mass_kg += mass;
      } else {
        ++s.oversize_count;
        s.oversize_mass_kg += mass;
      }
      ++id;
    }
  }
  core::RunFileWriter w(path, c, seed, 1e-5);
  w.append(feed);
  w.append(attempts);
  w.append(outflow);
  w.write_summary(summary);
  w.finish();
  return c;
}

/// Three designs of the aperture-shape kind: a square, a slot along the flow and one across it.
inline std::vector<SyntheticDesign> synthetic_designs() {
  return {{"square", 3.5, 3.5, 3.0, 3.0},
          {"slot-along", 3.5, 7.0, 3.0, 6.0},
          {"slot-across", 7.0, 3.5, 6.0, 3.0}};
}

}  // namespace sift::testing
