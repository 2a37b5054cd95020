// The case schema (core/case_schema.hpp) against the user guide's key tables and against the loader: every
// check is generated from the schema, so a key added there is covered here without a new test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "sift/core/case.hpp"
#include "sift/core/case_schema.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/case.hpp"

namespace {

using sift::core::case_schema;
using sift::core::CaseKey;
using sift::core::KeyKind;

// A value for each required key, by field: a valid case once the optional keys are left out. Distinct
// values where a mix-up of two keys would otherwise go unseen.
const std::map<std::string, std::string> kRequired = {
    {"deck.aperture_x_mm", "3.5"},
    {"deck.aperture_y_mm", "5.0"},
    {"deck.bar_x_mm", "3.0"},
    {"deck.bar_y_mm", "2.5"},
    {"deck.length_mm", "600"},
    {"deck.width_mm", "65"},
    {"deck.thickness_mm", "1.0"},
    {"deck.incline_deg", "15"},
    {"vibration.amplitude_mm", "1.0"},
    {"vibration.frequency_hz", "20"},
    {"vibration.angle_deg", "90"},
    {"material.density_kg_m3", "2500"},
    {"material.young_pa", "1e7"},
    {"material.poisson", "0.29"},
    {"material.sliding_friction", "0.3"},
    {"material.rolling_friction", "0.002"},
    {"material.damping_s", "1e-5"},
    {"deck_contact.sliding_friction", "0.4"},
    {"deck_contact.rolling_friction", "0.003"},
    {"deck_contact.damping_s", "2e-5"},
    {"feed.rate_kg_s", "0.1"},
    {"feed.diameters_mm", "[1.5, 2.0, 3.0]"},
    {"feed.mass_fractions", "[0.3, 0.3, 0.4]"},
    {"run.end_time_s", "1.0"},
};

// The case file with `values` (by field), section by section in schema order.
std::string case_toml(const std::map<std::string, std::string>& values) {
  std::string out, section;
  for (const auto& k : case_schema()) {
    if (k.section != section) {
      section = k.section;
      out += "[" + section + "]\n";
    }
    if (const auto it = values.find(k.field()); it != values.end())
      out += std::string(k.key) + " = " + it->second + "\n";
  }
  return out;
}

std::string with(std::map<std::string, std::string> values, const std::string& field, const std::string& v) {
  values[field] = v;
  return case_toml(values);
}

// A number as TOML writes it, exactly (an integer key as an integer).
std::string toml_number(double v, KeyKind kind) {
  if (kind == KeyKind::kInteger) return std::to_string(static_cast<std::int64_t>(v));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string value_text(const CaseKey& k, double v) {
  const std::string one = toml_number(v, k.kind);
  return k.kind == KeyKind::kNumberArray ? "[" + one + "]" : one;
}

// The upper bound in the case of kRequired: the other key's value where the schema says so.
double upper_bound(const CaseKey& k) {
  if (k.range.hi_key.empty()) return k.range.hi;
  return std::stod(kRequired.at(std::string(k.range.hi_key)));
}

sift::core::Case load(const std::string& text) {
  auto c = sift::core::parse_case(text);
  c.source_text.clear();  // the text differs where the values do not
  return c;
}

sift::core::InputError error_of(const std::string& text) {
  try {
    sift::core::parse_case(text);
  } catch (const sift::core::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return {"", "", ""};
}

TEST(CaseSchema, RequiredValuesOfThisTestCoverTheSchema) {
  for (const auto& k : case_schema())
    if (k.required) {
      EXPECT_TRUE(kRequired.count(k.field())) << "give kRequired a value for " << k.field();
    }
  for (const auto& [field, v] : kRequired) {
    const CaseKey* k = sift::core::find_case_key(field);
    ASSERT_NE(k, nullptr) << field;
    EXPECT_TRUE(k->required) << field;
  }
  EXPECT_NO_THROW(sift::core::parse_case(case_toml(kRequired)));
}

TEST(CaseSchema, LookupAndRangeText) {
  EXPECT_EQ(&sift::core::case_key("feed", "rate_kg_s"), sift::core::find_case_key("feed.rate_kg_s"));
  EXPECT_EQ(sift::core::find_case_key("feed.rate"), nullptr);
  EXPECT_EQ(sift::core::find_case_key("feedrate_kg_s"), nullptr);
  EXPECT_THROW(sift::core::case_key("feed", "rate"), std::out_of_range);
  sift::core::KeyRange r;
  r.lo = 0;
  r.hi = 1000;
  r.lo_open = true;
  EXPECT_EQ(sift::core::format_range(r), "(0, 1000]");
  r.hi = std::numeric_limits<double>::infinity();
  r.hi_open = true;
  EXPECT_EQ(sift::core::format_range(r), "(0, inf)");
  r.hi_key = "deck.length_mm";
  EXPECT_EQ(sift::core::format_range(r), "(0, deck.length_mm)");
  EXPECT_EQ(sift::core::format_range(r, 600.0), "(0, 600)");
  EXPECT_TRUE(r.contains(600 - 1e-9, 600));
  EXPECT_FALSE(r.contains(600, 600));
  EXPECT_FALSE(r.contains(0, 600));
}

TEST(CaseSchema, EachKeyIsOnceAndComplete) {
  std::set<std::string> seen;
  for (const auto& k : case_schema()) {
    EXPECT_TRUE(seen.insert(k.field()).second) << k.field() << " twice";
    EXPECT_FALSE(k.unit.empty()) << k.field();
    EXPECT_FALSE(k.meaning.empty()) << k.field();
    // An optional key says what it is when absent.
    if (!k.required && k.kind != KeyKind::kString) {
      EXPECT_TRUE(k.default_value || !k.default_note.empty()) << k.field();
    }
    if (k.default_value) {
      EXPECT_TRUE(k.range.contains(*k.default_value, upper_bound(k))) << k.field();
      EXPECT_FALSE(k.required) << k.field();
    }
    if (!k.range.hi_key.empty()) {
      EXPECT_NE(sift::core::find_case_key(k.range.hi_key), nullptr) << k.field();
    }
  }
}

// Absent, each optional key takes the schema's default: the case loads as with the default written out.
// Written with another value it loads differently, so the comparison sees the key.
TEST(CaseSchema, LoaderHonoursEachDefault) {
  const auto base = load(case_toml(kRequired));
  int checked = 0;
  for (const auto& k : case_schema()) {
    if (k.required) continue;
    if (k.kind == KeyKind::kString) {
      EXPECT_EQ(load(with(kRequired, k.field(), "\"\"")), base) << k.field();
      EXPECT_NE(load(with(kRequired, k.field(), "\"x\"")), base) << k.field();
      ++checked;
      continue;
    }
    if (!k.default_value) continue;  // derived by the loader ("automatic"): the loader's tests check it
    const double d = *k.default_value, hi = upper_bound(k);
    EXPECT_EQ(load(with(kRequired, k.field(), value_text(k, d))), base) << k.field();
    const double other = std::isfinite(hi) ? (d + hi) / 2 : 2 * d + 1;
    const double v = k.kind == KeyKind::kInteger ? std::floor(other) : other;
    EXPECT_NE(load(with(kRequired, k.field(), value_text(k, v))), base) << k.field() << " = " << v;
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(CaseSchema, EachRequiredKeyMissingIsNamed) {
  for (const auto& k : case_schema()) {
    if (!k.required) continue;
    auto values = kRequired;
    values.erase(k.field());
    const auto e = error_of(case_toml(values));
    EXPECT_EQ(e.field(), k.field());
    EXPECT_EQ(e.value(), "(missing)") << k.field();
  }
}

// A value just outside each end of each numeric key's range is an InputError (exit status 2) naming the
// key, the value, and the range as the schema formats it.
TEST(CaseSchema, LoaderRejectsJustOutsideEachRange) {
  int checked = 0;
  for (const auto& k : case_schema()) {
    if (k.kind == KeyKind::kString) continue;
    const double hi = upper_bound(k);
    const bool integer = k.kind == KeyKind::kInteger;
    std::vector<double> outside;
    if (std::isfinite(k.range.lo))
      outside.push_back(k.range.lo_open ? k.range.lo
                        : integer       ? k.range.lo - 1
                                        : k.range.lo - 1e-9 * std::max(1.0, std::abs(k.range.lo)));
    if (std::isfinite(hi))
      outside.push_back(k.range.hi_open ? hi : integer ? hi + 1 : hi + 1e-9 * std::max(1.0, std::abs(hi)));
    for (double v : outside) {
      const auto e = error_of(with(kRequired, k.field(), value_text(k, v)));
      const std::string field = k.field() + (k.kind == KeyKind::kNumberArray ? "[0]" : "");
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_EQ(e.value(), sift::core::format_number(v)) << e.what();
      EXPECT_NE(e.allowed().find(sift::core::format_range(k.range, hi)), std::string::npos) << e.what();
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

// The user guide's key tables ("| key | unit | range | meaning |" under "### [section]" in "Case files"),
// by field: unit and range cells. A row may list several keys ("`bar_x_mm`, `bar_y_mm`").
struct GuideRow {
  std::string unit, range;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(' ');
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(' ') - a + 1);
}

std::map<std::string, GuideRow> guide_tables() {
  std::ifstream in(std::filesystem::path(SIFT_SOURCE_DIR) / "docs" / "user-guide.md");
  EXPECT_TRUE(in) << "docs/user-guide.md";
  std::map<std::string, GuideRow> rows;
  std::string line, section;
  bool in_cases = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_cases = line == "## Case files";
    if (!in_cases) continue;
    if (line.rfind("### [", 0) == 0) section = line.substr(5, line.find(']') - 5);
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(1));
    for (std::string cell; std::getline(ss, cell, '|');) cells.push_back(trim(cell));
    EXPECT_GE(cells.size(), 4u) << line;
    if (cells.size() < 4) continue;
    std::stringstream keys(cells[0]);
    for (std::string key; std::getline(keys, key, ',');) {
      key = trim(key);
      EXPECT_TRUE(key.size() > 2 && key.front() == '`' && key.back() == '`') << line;
      const std::string field = section + "." + key.substr(1, key.size() - 2);
      EXPECT_FALSE(rows.count(field)) << field << " twice in the guide";
      rows[field] = {cells[1], cells[2]};
    }
  }
  return rows;
}

TEST(CaseSchema, UserGuideTablesMatchTheSchema) {
  const auto rows = guide_tables();
  for (const auto& k : case_schema()) {
    const auto it = rows.find(k.field());
    if (it == rows.end()) {
      ADD_FAILURE() << k.field() << " is not in the user guide's table of [" << k.section << "]";
      continue;
    }
    EXPECT_EQ(it->second.unit, k.unit) << k.field();
    EXPECT_EQ(it->second.range, sift::core::guide_range_text(k)) << k.field();
  }
  for (const auto& [field, row] : rows)
    EXPECT_NE(sift::core::find_case_key(field), nullptr)
        << field << " is in the user guide, not in the schema";
}

}  // namespace
