// Harness (b): measured passings as CSV (core::parse_measured_csv, behind `sift fit lab.csv`). An accepted
// file must give designs that a fit can use (counts finite and consistent, fractions in [0, 1], a feed
// distribution), and what the writer makes of them must read back to the same designs.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "case_invariants.hpp"
#include "fuzz_common.hpp"
#include "sift/io/measured_csv.hpp"

namespace {

using sift::fuzz::finite_non_negative;
using sift::fuzz::finite_positive;
using sift::fuzz::require;

void check(const std::vector<sift::core::MeasuredDesign>& designs) {
  require(!designs.empty(), "no designs");
  for (const auto& m : designs) {
    const std::string where = "design " + m.design.name;
    require(!m.design.name.empty(), "a design without a name");
    sift::fuzz::check_design(m.design, where);
    require(m.segments >= 0 && m.segments <= 10000, where + ": segments outside [0, 10000]");
    const auto& f = m.feed;
    require(finite_non_negative(f.mass_rate_kg_s), where + ": feed rate not >= 0");
    require(finite_non_negative(f.zone_start) && finite_positive(f.zone_length), where + ": feed zone");
    require(f.zone_start + f.zone_length <= m.design.length * (1 + 1e-9), where + ": feed zone off the deck");
    require(!m.passing.classes.empty(), where + ": no classes");
    require(m.passing.classes.size() == f.classes.size(), where + ": feed and passing classes differ");
    double mass = 0, previous = 0;
    for (std::size_t k = 0; k < f.classes.size(); ++k) {
      const auto& c = m.passing.classes[k];
      const std::string cls = where + " class " + std::to_string(k);
      require(finite_positive(c.diameter) && c.diameter > previous, cls + ": diameters not > 0 increasing");
      previous = c.diameter;
      require(c.diameter == f.classes[k].diameter, cls + ": feed class diameter differs");
      const double w = f.classes[k].mass_fraction;
      require(std::isfinite(w) && w >= 0 && w <= 1, cls + ": mass fraction outside [0, 1]");
      mass += w;
      require(finite_non_negative(c.fed_count) && finite_non_negative(c.passed_count) &&
                  finite_non_negative(c.leaving_count),
              cls + ": counts not finite >= 0");
      const double trials = sift::core::binomial_trials(c);
      require(c.passed_count <= trials * (1 + 1e-9), cls + ": passed more than its trials");
      require(std::isfinite(c.fraction_passing) && c.fraction_passing >= 0 && c.fraction_passing <= 1,
              cls + ": fraction passing outside [0, 1]");
      require(std::isfinite(c.dispersion) && c.dispersion >= 1, cls + ": dispersion not >= 1");
      if (!c.along_deck_fraction.empty()) {
        require(c.along_deck_fraction.size() == static_cast<std::size_t>(m.segments),
                cls + ": along-deck fractions not one per segment");
        double share = 0;
        for (double s : c.along_deck_fraction) {
          require(std::isfinite(s) && s >= 0 && s <= 1, cls + ": an along-deck fraction outside [0, 1]");
          share += s;
        }
        require(share <= 1 + 1e-9, cls + ": along-deck fractions sum above 1");
      } else {
        require(m.segments == 0, cls + ": no along-deck fractions in a design with segments");
      }
    }
    require(std::abs(mass - 1) <= 1e-6, where + ": mass fractions do not sum to 1");
  }
}

bool close(double a, double b) {
  return a == b || std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

/// The writer's text for accepted designs reads back to the same designs (or the writer refuses them
/// with an InputError: names it cannot hold, say).
void check_round_trip(const std::vector<sift::core::MeasuredDesign>& designs) {
  std::string text;
  if (!sift::fuzz::accepted([&] { text = sift::core::format_measured_csv(designs); })) return;
  std::vector<sift::core::MeasuredDesign> back;
  if (!sift::fuzz::accepted([&] { back = sift::core::parse_measured_csv(text, "round trip"); }))
    sift::fuzz::fail("format_measured_csv wrote a CSV that does not read back:\n" + text);
  require(back.size() == designs.size(), "round trip: another number of designs");
  for (std::size_t i = 0; i < back.size(); ++i) {
    const auto &a = designs[i], &b = back[i];
    require(a.design.name == b.design.name, "round trip: design name");
    require(a.segments == b.segments, "round trip: segments of " + a.design.name);
    require(close(a.design.aperture_x, b.design.aperture_x) &&
                close(a.design.aperture_y, b.design.aperture_y) && close(a.design.bar_x, b.design.bar_x) &&
                close(a.design.bar_y, b.design.bar_y) && close(a.design.length, b.design.length),
            "round trip: geometry of " + a.design.name);
    require(a.passing.classes.size() == b.passing.classes.size(), "round trip: classes of " + a.design.name);
    for (std::size_t k = 0; k < a.passing.classes.size(); ++k) {
      const auto &p = a.passing.classes[k], &q = b.passing.classes[k];
      require(close(p.diameter, q.diameter) && close(p.fed_count, q.fed_count) &&
                  close(p.passed_count, q.passed_count) && close(p.leaving_count, q.leaving_count) &&
                  std::abs(p.fraction_passing - q.fraction_passing) <= 1e-9,
              "round trip: counts of " + a.design.name + " class " + std::to_string(k));
      require(std::abs(a.feed.classes[k].mass_fraction - b.feed.classes[k].mass_fraction) <= 1e-9,
              "round trip: mass fraction of " + a.design.name + " class " + std::to_string(k));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<sift::core::MeasuredDesign> designs;
  if (!sift::fuzz::accepted([&] { designs = sift::core::parse_measured_csv(text, "fuzz.csv"); })) return 0;
  check(designs);
  check_round_trip(designs);
  return 0;
}
