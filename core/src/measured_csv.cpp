#include "sift/core/measured_csv.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"

namespace sift::core {
namespace {

constexpr std::array<const char*, 10> kColumns = {"design",   "aperture_x_mm", "aperture_y_mm", "bar_x_mm",
                                                  "bar_y_mm", "length_mm",     "diameter_mm",   "segment",
                                                  "fed",      "passed"};
enum Column { kDesign, kApX, kApY, kBarX, kBarY, kLength, kDiameter, kSegment, kFed, kPassed };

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

struct Where {
  const std::string& origin;
  std::size_t line;
  std::string at(int column) const {
    return origin + ":" + std::to_string(line) + ":" + kColumns[column] + " (column " +
           std::to_string(column + 1) + ")";
  }
};

double number(const Where& w, int column, const std::string& text, double lo, bool lo_open, double hi) {
  double v = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  const std::string range =
      std::string(lo_open ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
    throw InputError(w.at(column), '"' + text + '"', "a number in " + range);
  if ((lo_open ? v <= lo : v < lo) || v > hi) throw InputError(w.at(column), text, range);
  return v;
}

double count(const Where& w, int column, const std::string& text) {
  const double v = number(w, column, text, 0.0, false, 1e15);
  if (v != std::floor(v)) throw InputError(w.at(column), text, "a whole count of particles (not a fraction)");
  return v;
}

struct ClassRows {
  std::optional<double> fed, passed;             // overall row
  std::map<int, std::pair<double, double>> seg;  // segment -> (fed, passed)
  std::size_t line = 0;                          // first row, for messages
};

struct DesignRows {
  std::array<double, 5> geometry{};  // ax, ay, bx, by, L in mm
  std::size_t line = 0;
  std::map<double, ClassRows> classes;  // by diameter in mm
};

}  // namespace

std::vector<MeasuredDesign> parse_measured_csv(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  bool header_seen = false;
  std::vector<std::string> order;  // designs in order of first appearance
  std::map<std::string, DesignRows> designs;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto fields = split(t);
    const Where w{origin, line_no};
    if (!header_seen) {
      for (std::size_t c = 0; c < kColumns.size(); ++c) {
        const std::string got = c < fields.size() ? fields[c] : "(missing)";
        if (got != kColumns[c]) {
          throw InputError(
              origin + ":" + std::to_string(line_no) + ": header column " + std::to_string(c + 1), got,
              std::string("\"") + kColumns[c] +
                  "\" (header: design,aperture_x_mm,aperture_y_mm,"
                  "bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,passed)");
        }
      }
      if (fields.size() > kColumns.size())
        throw InputError(
            origin + ":" + std::to_string(line_no) + ": header column " + std::to_string(kColumns.size() + 1),
            fields[kColumns.size()], "no further columns");
      header_seen = true;
      continue;
    }
    if (fields.size() != kColumns.size()) {
      throw InputError(origin + ":" + std::to_string(line_no), std::to_string(fields.size()) + " columns",
                       std::to_string(kColumns.size()) + " comma-separated columns");
    }
    if (fields[kDesign].empty()) throw InputError(w.at(kDesign), "(empty)", "a design name");
    std::array<double, 5> geometry{};
    for (int c = kApX; c <= kLength; ++c) {
      geometry[c - kApX] = number(w, c, fields[c], 0.0, c == kApX || c == kApY || c == kLength, 1e5);
    }
    const double d_mm = number(w, kDiameter, fields[kDiameter], 0.0, true, 1e4);
    std::optional<int> segment;
    if (!fields[kSegment].empty()) {
      const double s = number(w, kSegment, fields[kSegment], 1.0, false, 1e4);
      if (s != std::floor(s))
        throw InputError(w.at(kSegment), fields[kSegment], "empty or a whole number >= 1");
      segment = static_cast<int>(s);
    }
    const double fed = count(w, kFed, fields[kFed]);
    if (fed <= 0) throw InputError(w.at(kFed), fields[kFed], "a count >= 1");
    const double passed = count(w, kPassed, fields[kPassed]);
    if (passed > fed) throw InputError(w.at(kPassed), fields[kPassed], "at most fed = " + fields[kFed]);

    auto [it, inserted] = designs.try_emplace(fields[kDesign]);
    DesignRows& dr = it->second;
    if (inserted) {
      order.push_back(fields[kDesign]);
      dr.geometry = geometry;
      dr.line = line_no;
    } else {
      for (int c = kApX; c <= kLength; ++c) {
        if (geometry[c - kApX] != dr.geometry[c - kApX]) {
          throw InputError(w.at(c), fields[c],
                           "the value of design " + fields[kDesign] + " on line " + std::to_string(dr.line) +
                               " (" + std::to_string(dr.geometry[c - kApX]) + ")");
        }
      }
    }
    ClassRows& cr = dr.classes[d_mm];
    if (cr.line == 0) cr.line = line_no;
    if (!segment) {
      if (cr.fed) throw InputError(w.at(kSegment), "(empty)", "one overall row per design and diameter");
      cr.fed = fed;
      cr.passed = passed;
    } else {
      if (cr.seg.count(*segment))
        throw InputError(w.at(kSegment), fields[kSegment], "one row per design, diameter and segment");
      cr.seg[*segment] = {fed, passed};
    }
  }
  if (!header_seen)
    throw InputError(origin, "(no header)", "a CSV starting with design,aperture_x_mm,...,fed,passed");
  if (designs.empty()) throw InputError(origin, "(no data rows)", "at least one data row");

  std::vector<MeasuredDesign> out;
  for (const auto& name : order) {
    const DesignRows& dr = designs.at(name);
    MeasuredDesign m;
    m.design.name = name;
    m.design.aperture_x = units::from_mm(dr.geometry[0]);
    m.design.aperture_y = units::from_mm(dr.geometry[1]);
    m.design.bar_x = units::from_mm(dr.geometry[2]);
    m.design.bar_y = units::from_mm(dr.geometry[3]);
    m.design.length = units::from_mm(dr.geometry[4]);
    int segments = 0;
    for (const auto& [d, cr] : dr.classes)
      if (!cr.seg.empty()) segments = std::max(segments, cr.seg.rbegin()->first);
    m.segments = segments;
    m.passing.design = m.design;
    double mass_sum = 0;
    for (const auto& [d_mm, cr] : dr.classes) {
      const Where w{origin, cr.line};
      ClassPassing c;
      c.diameter = units::from_mm(d_mm);
      double fed = cr.fed.value_or(0.0);
      if (!cr.seg.empty()) {
        double seg_passed = 0;
        const double seg_fed = cr.seg.begin()->second.first;
        c.along_deck_fraction.assign(static_cast<std::size_t>(segments), 0.0);
        for (const auto& [s, fp] : cr.seg) {
          if (fp.first != seg_fed || (cr.fed && fp.first != *cr.fed)) {
            throw InputError(w.at(kFed), std::to_string(fp.first),
                             "the same fed count on every row of design " + name + ", diameter " +
                                 std::to_string(d_mm) + " mm");
          }
          seg_passed += fp.second;
          c.along_deck_fraction[s - 1] = fp.second / seg_fed;
        }
        if (seg_passed > seg_fed)
          throw InputError(w.at(kPassed), std::to_string(seg_passed) + " (sum over segments)",
                           "at most fed = " + std::to_string(seg_fed));
        if (cr.passed && segments > 0 && seg_passed != *cr.passed) {
          throw InputError(w.at(kPassed), std::to_string(*cr.passed),
                           "the sum over its segments (" + std::to_string(seg_passed) + ")");
        }
        fed = seg_fed;
        c.passed_count = seg_passed;
      } else {
        c.passed_count = *cr.passed;
        if (segments > 0)
          throw InputError(w.at(kSegment), "(only an overall row)",
                           "segment rows for every class of design " + name + " (others have them)");
      }
      c.fed_count = fed;
      c.fraction_passing = c.passed_count / c.fed_count;
      m.passing.classes.push_back(c);
      m.feed.classes.push_back({c.diameter, fed * d_mm * d_mm * d_mm});
      mass_sum += fed * d_mm * d_mm * d_mm;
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

}  // namespace sift::core
