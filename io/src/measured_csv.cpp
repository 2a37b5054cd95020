#include "sift/io/measured_csv.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "sift/core/case_schema.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"

namespace sift::core {
namespace {

// Columns in the writer's order: the ten required ones (the original format), then the optional ones.
enum Column {
  kDesign,
  kApX,
  kApY,
  kBarX,
  kBarY,
  kLength,
  kDiameter,
  kSegment,
  kFed,
  kPassed,
  kWidth,
  kThickness,
  kIncline,
  kAmplitude,
  kFrequency,
  kVibrationAngle,
  kFeedRate,
  kZoneStart,
  kZoneLength,
  kMassFraction,
  kLeaving,
  kDispersion,
  kColumnCount
};
constexpr int kRequiredCount = kPassed + 1;

/// What a column's value belongs to: one row, a design (every row of a design agrees), or a class (every
/// row of a design and diameter agrees).
enum class Scope { kRow, kDesign, kClass };

struct ColumnSpec {
  const char* name;
  Scope scope;
  double lo, hi;  // allowed range (design: a name, no range), unless the case schema has the key
  bool lo_open;
  const char* case_field = nullptr;  // the case file's key of the same quantity: its range is the rule
};

constexpr std::array<ColumnSpec, kColumnCount> kSpecs = {{
    {"design", Scope::kDesign, 0, 0, false},
    {"aperture_x_mm", Scope::kDesign, 0, 0, false, "deck.aperture_x_mm"},
    {"aperture_y_mm", Scope::kDesign, 0, 0, false, "deck.aperture_y_mm"},
    {"bar_x_mm", Scope::kDesign, 0, 0, false, "deck.bar_x_mm"},
    {"bar_y_mm", Scope::kDesign, 0, 0, false, "deck.bar_y_mm"},
    {"length_mm", Scope::kDesign, 0, 0, false, "deck.length_mm"},
    {"diameter_mm", Scope::kRow, 0, 1e4, true},
    {"segment", Scope::kRow, 1, 1e4, false},
    {"fed", Scope::kClass, 0, 1e15, false},
    {"passed", Scope::kRow, 0, 1e15, false},
    {"width_mm", Scope::kDesign, 0, 0, false, "deck.width_mm"},
    {"thickness_mm", Scope::kDesign, 0, 0, false, "deck.thickness_mm"},
    {"incline_deg", Scope::kDesign, 0, 0, false, "deck.incline_deg"},
    {"amplitude_mm", Scope::kDesign, 0, 0, false, "vibration.amplitude_mm"},
    {"frequency_hz", Scope::kDesign, 0, 0, false, "vibration.frequency_hz"},
    {"vibration_angle_deg", Scope::kDesign, 0, 0, false, "vibration.angle_deg"},
    {"feed_rate_kg_s", Scope::kDesign, 0, 0, false, "feed.rate_kg_s"},
    {"zone_start_mm", Scope::kDesign, 0, 1e5, false},  // and inside the deck (checked with length_mm)
    {"zone_length_mm", Scope::kDesign, 0, 1e5, true},  // likewise
    {"mass_fraction", Scope::kClass, 0, 1, false},
    {"leaving", Scope::kClass, 0, 1e15, true},
    {"dispersion", Scope::kClass, 1, 1e6, false},
}};

/// Relative tolerance of sums of counts (segments against the overall row, segments against the trials):
/// a noise-free prediction written as fractional counts rounds each.
constexpr double kCountTolerance = 1e-9;

/// Shortest text that reads back to the same double; whole numbers (counts) without an exponent.
std::string fmt(double v) {
  char buf[64];
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// A value in file units (mm, degrees): the shortest text that converts back to exactly `si`, so that
/// 15 degrees is written as 15 and not as its radians' nearest decimal in degrees (14.999999999999998).
std::string fmt_unit(double si, double (*to_unit)(double), double (*from_unit)(double)) {
  char buf[64];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, to_unit(si));
    if (from_unit(std::strtod(buf, nullptr)) == si) return fmt(std::strtod(buf, nullptr));
  }
  return fmt(to_unit(si));
}

std::string mm(double m) {
  return fmt_unit(m, &units::to_mm, &units::from_mm);
}
std::string deg(double rad) {
  return fmt_unit(rad, &units::to_deg, &units::from_deg);
}

/// A column's allowed values: those of the case file's key where there is one (one rule for both), else
/// the column's own.
KeyRange range_of(const ColumnSpec& s) {
  if (s.case_field) return find_case_key(s.case_field)->range;
  return {s.lo, s.hi, s.lo_open, false};
}

std::string range_text(const ColumnSpec& s) {
  return format_range(range_of(s));
}

std::string all_columns() {
  std::string s;
  for (const auto& c : kSpecs) {
    if (!s.empty()) s += ',';
    s += c.name;
  }
  return s;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(std::string_view(line).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

/// Where a value sits: origin, line and the column's name and position in this file's header.
struct Where {
  const std::string& origin;
  std::size_t line;
  const std::array<int, kColumnCount>& position;
  std::string at(int column) const {
    return origin + ":" + std::to_string(line) + ":" + kSpecs[column].name + " (column " +
           std::to_string(position[column] + 1) + ")";
  }
};

double number(const Where& w, int column, const std::string& text) {
  const ColumnSpec& s = kSpecs[column];
  double v = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
    throw InputError(w.at(column), text.empty() ? "(empty)" : '"' + text + '"',
                     "a number in " + range_text(s));
  if (!range_of(s).contains(v)) throw InputError(w.at(column), text, range_text(s));
  return v;
}

std::string show(const std::optional<double>& v) {
  return v ? fmt(*v) : "(empty)";
}

using Values = std::array<std::optional<double>, kColumnCount>;

struct ClassRows {
  Values first;                  // the class-scope values of its first row
  std::optional<double> passed;  // overall row
  std::size_t overall_line = 0;  // the overall row, for messages
  std::string overall_text;      // its `passed` as written
  std::map<int, double> seg;     // segment -> passed
  std::size_t line = 0;          // first row, for messages
};

struct DesignRows {
  Values first;  // the design-scope values of its first row
  std::size_t line = 0;
  std::map<double, ClassRows> classes;  // by diameter in mm
};

}  // namespace

std::vector<std::string> measured_csv_columns() {
  std::vector<std::string> out;
  for (const auto& c : kSpecs) out.emplace_back(c.name);
  return out;
}

std::vector<MeasuredDesign> parse_measured_csv(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  bool header_seen = false;
  std::array<int, kColumnCount> position;  // column -> index in this file's rows, -1 when absent
  position.fill(-1);
  std::size_t width = 0;           // columns per row
  std::vector<std::string> order;  // designs in order of first appearance
  std::map<std::string, DesignRows> designs;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto fields = split(t);
    const Where w{origin, line_no, position};
    if (!header_seen) {
      const std::string here = origin + ":" + std::to_string(line_no) + ": header column ";
      for (std::size_t k = 0; k < fields.size(); ++k) {
        int found = -1;
        for (int c = 0; c < kColumnCount; ++c)
          if (fields[k] == kSpecs[c].name) found = c;
        if (found < 0) {
          throw InputError(here + std::to_string(k + 1), fields[k].empty() ? "(empty)" : fields[k],
                           "one of " + all_columns() + " (the first ten required)");
        }
        if (position[found] >= 0) {
          throw InputError(here + std::to_string(k + 1), fields[k],
                           "each column once (also column " + std::to_string(position[found] + 1) + ")");
        }
        position[found] = static_cast<int>(k);
      }
      for (int c = 0; c < kRequiredCount; ++c) {
        if (position[c] < 0) {
          throw InputError(origin + ":" + std::to_string(line_no) + ": header",
                           std::string("(no column ") + kSpecs[c].name + ")",
                           "a header with the required columns "
                           "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,"
                           "segment,fed,passed (and any of the optional ones)");
        }
      }
      width = fields.size();
      header_seen = true;
      continue;
    }
    if (fields.size() != width) {
      throw InputError(origin + ":" + std::to_string(line_no), std::to_string(fields.size()) + " columns",
                       std::to_string(width) + " comma-separated columns, as in the header");
    }
    const std::string& name = fields[position[kDesign]];
    if (name.empty()) throw InputError(w.at(kDesign), "(empty)", "a design name");
    Values v;
    for (int c = kDesign + 1; c < kColumnCount; ++c) {
      if (position[c] < 0) continue;
      const std::string& f = fields[position[c]];
      // Empty: the segment column's "overall row", an optional column's default.
      if (f.empty() && (c == kSegment || c >= kRequiredCount)) continue;
      v[c] = number(w, c, f);
    }
    if (v[kSegment] && *v[kSegment] != std::floor(*v[kSegment]))
      throw InputError(w.at(kSegment), fields[position[kSegment]], "empty or a whole number in [1, 10000]");
    const double trials = v[kLeaving] ? *v[kLeaving] : *v[kFed];
    if (*v[kPassed] > trials) {
      throw InputError(w.at(kPassed), fields[position[kPassed]],
                       std::string("at most ") + (v[kLeaving] ? "leaving" : "fed") + " = " + fmt(trials));
    }

    auto [it, inserted] = designs.try_emplace(name);
    DesignRows& dr = it->second;
    if (inserted) {
      order.push_back(name);
      dr.line = line_no;
      dr.first = v;
      // The feed zone lies on the deck (as in a case file), the absent one of the two at its default.
      const double length = *v[kLength];
      if (v[kZoneStart] && *v[kZoneStart] > length)
        throw InputError(w.at(kZoneStart), fmt(*v[kZoneStart]), "[0, length_mm = " + fmt(length) + "]");
      if (v[kZoneLength] && *v[kZoneLength] > length)
        throw InputError(w.at(kZoneLength), fmt(*v[kZoneLength]), "(0, length_mm = " + fmt(length) + "]");
      // Without either column the default zone (0 to 50 mm) must fit too: a shorter deck would have its
      // particles fed beyond its end (docs/testing.md, "Fuzzing").
      const double start = v[kZoneStart].value_or(0.0), zone = v[kZoneLength].value_or(50.0);
      if (start + zone > length * (1 + 1e-12)) {
        if (!v[kZoneStart] && !v[kZoneLength])
          throw InputError(w.at(kLength), fmt(length),
                           ">= 50, the default feed zone (0 to 50 mm), or zone_start_mm and zone_length_mm "
                           "columns that put the feed zone on the deck");
        const int c = v[kZoneLength] ? kZoneLength : kZoneStart;
        throw InputError(w.at(c), fmt(*v[c]),
                         "a feed zone on the deck: zone_start_mm + zone_length_mm (default 50) <= "
                         "length_mm = " +
                             fmt(length));
      }
    } else {
      for (int c = kDesign + 1; c < kColumnCount; ++c) {
        if (kSpecs[c].scope != Scope::kDesign || position[c] < 0 || v[c] == dr.first[c]) continue;
        throw InputError(w.at(c), show(v[c]),
                         "the value of design " + name + " on line " + std::to_string(dr.line) + " (" +
                             show(dr.first[c]) + "): one value per design");
      }
    }
    ClassRows& cr = dr.classes[*v[kDiameter]];
    if (cr.line == 0) {
      cr.line = line_no;
      cr.first = v;
    } else {
      for (int c = kDesign + 1; c < kColumnCount; ++c) {
        if (kSpecs[c].scope != Scope::kClass || position[c] < 0 || v[c] == cr.first[c]) continue;
        throw InputError(w.at(c), show(v[c]),
                         "the value on line " + std::to_string(cr.line) + " (" + show(cr.first[c]) +
                             "): one value per design " + name + " and diameter " + fmt(*v[kDiameter]) +
                             " mm");
      }
    }
    if (!v[kSegment]) {
      if (cr.passed) throw InputError(w.at(kSegment), "(empty)", "one overall row per design and diameter");
      cr.passed = *v[kPassed];
      cr.overall_line = line_no;
      cr.overall_text = fields[position[kPassed]];
    } else {
      const int s = static_cast<int>(*v[kSegment]);
      if (cr.seg.count(s))
        throw InputError(w.at(kSegment), fields[position[kSegment]],
                         "one row per design, diameter and segment");
      cr.seg[s] = *v[kPassed];
    }
  }
  if (!header_seen)
    throw InputError(origin, "(no header)", "a CSV starting with design,aperture_x_mm,...,fed,passed");
  if (designs.empty()) throw InputError(origin, "(no data rows)", "at least one data row");

  std::vector<MeasuredDesign> out;
  for (const auto& name : order) {
    const DesignRows& dr = designs.at(name);
    const Values& g = dr.first;
    MeasuredDesign m;
    ScreenDesign& d = m.design;
    d.name = name;
    d.aperture_x = units::from_mm(*g[kApX]);
    d.aperture_y = units::from_mm(*g[kApY]);
    d.bar_x = units::from_mm(*g[kBarX]);
    d.bar_y = units::from_mm(*g[kBarY]);
    d.length = units::from_mm(*g[kLength]);
    if (g[kWidth]) d.width = units::from_mm(*g[kWidth]);
    if (g[kThickness]) d.thickness = units::from_mm(*g[kThickness]);
    if (g[kIncline]) d.incline_rad = units::from_deg(*g[kIncline]);
    if (g[kAmplitude]) d.amplitude = units::from_mm(*g[kAmplitude]);
    if (g[kFrequency]) d.frequency_hz = *g[kFrequency];
    if (g[kVibrationAngle]) d.vibration_angle_rad = units::from_deg(*g[kVibrationAngle]);
    if (g[kFeedRate]) m.feed.mass_rate_kg_s = *g[kFeedRate];
    if (g[kZoneStart]) m.feed.zone_start = units::from_mm(*g[kZoneStart]);
    if (g[kZoneLength]) m.feed.zone_length = units::from_mm(*g[kZoneLength]);

    int segments = 0;
    for (const auto& [dia, cr] : dr.classes)
      if (!cr.seg.empty()) segments = std::max(segments, cr.seg.rbegin()->first);
    m.segments = segments;
    m.passing.design = m.design;
    // Mass fractions: given on every class, or on none (then inferred from the fed counts).
    const bool given = g[kMassFraction].has_value();  // as on the design's first row
    double mass_sum = 0;
    for (const auto& [d_mm, cr] : dr.classes) {
      const Where w{origin, cr.line, position};
      const Values& cv = cr.first;
      if (cv[kMassFraction].has_value() != given) {
        throw InputError(w.at(kMassFraction), show(cv[kMassFraction]),
                         "a mass_fraction on every class of design " + name + " or on none (line " +
                             std::to_string(dr.line) + (given ? " has one)" : " has none)"));
      }
      ClassPassing c;
      c.diameter = units::from_mm(d_mm);
      c.fed_count = *cv[kFed];
      c.leaving_count = cv[kLeaving].value_or(0.0);
      c.dispersion = cv[kDispersion].value_or(1.0);
      const double trials = binomial_trials(c);
      if (!cr.seg.empty()) {
        double seg_passed = 0;
        c.along_deck_fraction.assign(static_cast<std::size_t>(segments), 0.0);
        for (const auto& [s, passed] : cr.seg) {
          seg_passed += passed;
          c.along_deck_fraction[s - 1] = trials > 0 ? passed / trials : 0.0;
        }
        const double tol = kCountTolerance * std::max(1.0, trials);
        if (seg_passed > trials + tol) {
          throw InputError(
              w.at(kPassed), fmt(seg_passed) + " (sum over segments)",
              std::string("at most ") + (cv[kLeaving] ? "leaving" : "fed") + " = " + fmt(trials));
        }
        if (cr.passed && std::abs(seg_passed - *cr.passed) > tol) {
          const Where wo{origin, cr.overall_line, position};
          throw InputError(wo.at(kPassed), cr.overall_text,
                           "the sum over its segments (" + fmt(seg_passed) + ")");
        }
        c.passed_count = cr.passed.value_or(seg_passed);
      } else {
        c.passed_count = *cr.passed;
        if (segments > 0)
          throw InputError(w.at(kSegment), "(only an overall row)",
                           "segment rows for every class of design " + name + " (others have them)");
      }
      c.fraction_passing = trials > 0 ? c.passed_count / trials : 0.0;
      m.passing.classes.push_back(c);
      const double mass = given ? *cv[kMassFraction] : c.fed_count * d_mm * d_mm * d_mm;
      m.feed.classes.push_back({c.diameter, mass});
      mass_sum += mass;
    }
    const Where w{origin, dr.line, position};
    if (given && std::abs(mass_sum - 1.0) > 1e-6) {
      throw InputError(w.at(kMassFraction), "(sum " + fmt(mass_sum) + ")",
                       "a sum of 1 over the classes of design " + name + " (the classes are its whole feed)");
    }
    if (!(mass_sum > 0)) {
      throw InputError(
          w.at(given ? kMassFraction : kFed), "(0 on every class)",
          "a feed: some class of design " + name +
              (given ? " with a mass_fraction > 0" : " with fed > 0 (or a mass_fraction column)"));
    }
    for (auto& sc : m.feed.classes) sc.mass_fraction /= mass_sum;
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<MeasuredDesign> read_measured_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("measured CSV", path, "a readable CSV file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_measured_csv(ss.str(), path);
}

MeasuredDesign measured_from_prediction(const PassingResult& prediction, const Feed& feed,
                                        double fed_per_class) {
  if (!(fed_per_class > 0) || !(fed_per_class <= 1e15))
    throw InputError("fed particles per class", fmt(fed_per_class), "(0, 1e+15]");
  MeasuredDesign m;
  m.design = prediction.design;
  m.feed = feed;
  m.passing = prediction;
  m.segments = 0;
  for (auto& c : m.passing.classes) {
    c.fed_count = fed_per_class;
    c.passed_count = c.fraction_passing * fed_per_class;
    c.leaving_count = 0;
    c.dispersion = 1;
    m.segments = std::max(m.segments, static_cast<int>(c.along_deck_fraction.size()));
  }
  return m;
}

std::string format_measured_csv(const std::vector<MeasuredDesign>& designs) {
  std::string out = all_columns() + "\n";
  for (const auto& m : designs) {
    const ScreenDesign& d = m.design;
    const std::string& name = d.name;
    const std::string what = "design " + (name.empty() ? std::string("(unnamed)") : name);
    if (name.empty() || name != trim(name) || name[0] == '#' ||
        name.find_first_of(",\"\n\r") != std::string::npos) {
      throw InputError(what + ": name", '"' + name + '"',
                       "a non-empty CSV field: no comma, quote or line break, no surrounding space, not "
                       "starting with '#'");
    }
    // Classes: the observed ones, and feed classes without an observation (fed 0), ascending.
    struct Row {
      ClassPassing c;
      std::optional<double> mass_fraction;
    };
    std::vector<Row> rows;
    auto feed_fraction = [&](double dia) -> std::optional<double> {
      for (const auto& sc : m.feed.classes)
        if (std::abs(sc.diameter - dia) <= 1e-9 * dia) return sc.mass_fraction;
      return std::nullopt;
    };
    for (const auto& c : m.passing.classes) {
      const auto w = feed_fraction(c.diameter);
      if (!w && !m.feed.classes.empty())
        throw InputError(what + ": class", mm(c.diameter) + " mm", "a class of the design's feed");
      rows.push_back({c, w});
    }
    std::size_t segments = 0;
    for (const auto& r : rows) segments = std::max(segments, r.c.along_deck_fraction.size());
    for (const auto& sc : m.feed.classes) {
      bool observed = false;
      for (const auto& c : m.passing.classes)
        observed = observed || std::abs(sc.diameter - c.diameter) <= 1e-9 * sc.diameter;
      if (observed) continue;
      ClassPassing c;
      c.diameter = sc.diameter;
      c.along_deck_fraction.assign(segments, 0.0);
      rows.push_back({c, sc.mass_fraction});
    }
    std::sort(rows.begin(), rows.end(),
              [](const Row& a, const Row& b) { return a.c.diameter < b.c.diameter; });

    // The design's columns, the same on every row.
    const std::string head = name + "," + mm(d.aperture_x) + "," + mm(d.aperture_y) + "," + mm(d.bar_x) +
                             "," + mm(d.bar_y) + "," + mm(d.length) + ",";
    const std::string tail_design = "," + mm(d.width) + "," + mm(d.thickness) + "," + deg(d.incline_rad) +
                                    "," + mm(d.amplitude) + "," + fmt(d.frequency_hz) + "," +
                                    deg(d.vibration_angle_rad) + "," + fmt(m.feed.mass_rate_kg_s) + "," +
                                    mm(m.feed.zone_start) + "," + mm(m.feed.zone_length) + ",";
    for (const auto& r : rows) {
      const ClassPassing& c = r.c;
      const std::string cls = what + ", class " + mm(c.diameter) + " mm";
      for (double x : {c.fed_count, c.passed_count, c.leaving_count}) {
        if (!(x >= 0) || !std::isfinite(x))
          throw InputError(cls + ": counts", fmt(x), "finite counts >= 0 (fed, passed, leaving)");
      }
      if (std::isnan(c.dispersion)) throw InputError(cls + ": dispersion", "nan", ">= 1");
      const double trials = binomial_trials(c);
      if (c.along_deck_fraction.size() != segments) {
        throw InputError(cls + ": along_deck_fraction",
                         std::to_string(c.along_deck_fraction.size()) + " segments",
                         "the " + std::to_string(segments) + " of the design's other classes");
      }
      if (trials > 0) {
        if (std::abs(c.passed_count / trials - c.fraction_passing) > kCountTolerance)
          throw InputError(cls + ": fraction_passing", fmt(c.fraction_passing),
                           "passed / trials = " + fmt(c.passed_count / trials) + " (counts that give it)");
      } else if (c.fraction_passing != 0 || c.passed_count != 0) {
        throw InputError(
            cls + ": counts", "(none)",
            "counts behind a fraction passing (core::measured_from_prediction for a prediction)");
      }
      double share = 0;
      for (double f : c.along_deck_fraction) share += f;
      if (segments > 0 && std::abs(share - c.fraction_passing) > kCountTolerance) {
        throw InputError(cls + ": along_deck_fraction", "(sum " + fmt(share) + ")",
                         "the fraction passing " + fmt(c.fraction_passing));
      }
      const std::string tail = tail_design + (r.mass_fraction ? fmt(*r.mass_fraction) : "") + "," +
                               (c.leaving_count > 0 ? fmt(c.leaving_count) : "") + "," +
                               fmt(std::max(1.0, c.dispersion)) + "\n";
      const std::string dia = mm(c.diameter);
      const std::string fed = fmt(c.fed_count);
      out += head + dia + ",," + fed + "," + fmt(c.passed_count) + tail;
      // Segment counts from the shares: whole where the class's counts are (lab data stay integers).
      const bool whole = trials == std::floor(trials) && c.passed_count == std::floor(c.passed_count);
      for (std::size_t s = 0; s < segments; ++s) {
        double passed = c.along_deck_fraction[s] * trials;
        if (whole && std::abs(passed - std::round(passed)) <= kCountTolerance * std::max(1.0, passed))
          passed = std::round(passed);
        out += head + dia + "," + std::to_string(s + 1) + "," + fed + "," + fmt(passed) + tail;
      }
    }
  }
  // What cannot be read back (a value outside a column's range, a feed zone off the deck) fails here, at
  // the writer, rather than in a later `sift fit`.
  try {
    if (!designs.empty()) parse_measured_csv(out, "(CSV being written)");
  } catch (const InputError& e) {
    throw InputError(e.field(), e.value(), e.allowed() + " (the CSV would not read back)");
  }
  return out;
}

void write_measured_csv(const std::string& path, const std::vector<MeasuredDesign>& designs,
                        const std::vector<std::string>& comments) {
  const std::string text = format_measured_csv(designs);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError("measured CSV", path, "a writable path");
  // The reader skips lines that start with '#': notes for a reader, never data.
  for (const auto& c : comments) {
    std::string line = c;
    for (auto& ch : line)
      if (ch == '\n' || ch == '\r') ch = ' ';
    out << "# " << line << "\n";
  }
  out << text;
  out.close();
  if (!out) throw RuntimeFailure("could not write " + path);
}

}  // namespace sift::core
