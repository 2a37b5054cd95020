#include "sift/io/explore.hpp"

#include <glob.h>
#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "sift/core/case_schema.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/case.hpp"
#include "sift/io/goal.hpp"
#include "toml_reader.hpp"

namespace sift::core {
namespace {

namespace fs = std::filesystem;
using detail::fmt_num;
using units::from_mm;
using units::to_mm;

std::string resolve(const std::string& base_dir, const std::string& rel) {
  const fs::path p(rel);
  return (p.is_absolute() ? p : fs::path(base_dir) / p).lexically_normal().string();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// The shortest text that reads back as exactly `v` (a valid TOML float or integer).
std::string exact_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// `text` with the given [run] keys set: an existing `key = ...` line of [run] is replaced (its old value
/// kept in a comment), a missing key is added after the [run] header. Line by line, as the case files are
/// written; parse_space checks that the result reads back with the values.
std::string with_run_keys(const std::string& text,
                          const std::vector<std::pair<std::string, std::string>>& keys) {
  if (keys.empty()) return text;
  std::vector<bool> done(keys.size(), false);
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  std::string section;
  std::ptrdiff_t run_header = -1;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string t = trim(lines[i]);
    if (!t.empty() && t[0] == '[') {
      const std::string name = t.substr(t.find_first_not_of('['));
      section = trim(name.substr(0, name.find(']')));
      if (section == "run" && run_header < 0) run_header = static_cast<std::ptrdiff_t>(i);
      continue;
    }
    if (section != "run" || t.empty() || t[0] == '#') continue;
    const auto eq = lines[i].find('=');
    if (eq == std::string::npos) continue;
    const std::string key = trim(lines[i].substr(0, eq));
    for (std::size_t k = 0; k < keys.size(); ++k) {
      if (done[k] || keys[k].first != key) continue;
      std::string old = trim(lines[i].substr(eq + 1));
      old = trim(old.substr(0, old.find('#')));
      lines[i] = key + " = " + keys[k].second + "  # sift explore (the case has " + old + ")";
      done[k] = true;
    }
  }
  std::vector<std::string> added;
  for (std::size_t k = 0; k < keys.size(); ++k)
    if (!done[k]) added.push_back(keys[k].first + " = " + keys[k].second + "  # sift explore");
  if (!added.empty()) {
    if (run_header < 0) {
      lines.push_back("[run]");
      run_header = static_cast<std::ptrdiff_t>(lines.size()) - 1;
    }
    lines.insert(lines.begin() + run_header + 1, added.begin(), added.end());
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

/// The files of data entry `k`: the file, or the files a pattern (* ? [...]) matches, sorted.
std::vector<std::string> expand(const std::string& entry, const std::string& resolved, std::size_t k) {
  const std::string field = "explore.data[" + std::to_string(k) + "]";
  if (resolved.find_first_of("*?[") == std::string::npos) {
    if (!fs::is_regular_file(resolved))
      throw InputError(field, "\"" + entry + "\"",
                       "an existing file (relative to the space file: " + resolved + "), or a pattern");
    return {resolved};
  }
  glob_t g{};
  const int rc = ::glob(resolved.c_str(), 0, nullptr, &g);
  std::vector<std::string> out;
  if (rc == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i)
      if (fs::is_regular_file(g.gl_pathv[i])) out.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  if (out.empty())
    throw InputError(field, "\"" + entry + "\"",
                     "a pattern that matches at least one file (" + resolved + ")");
  std::sort(out.begin(), out.end());
  return out;
}

std::string design_text(double ax, double ay) {
  return "a_x " + fmt_num(to_mm(ax)) + " mm, a_y " + fmt_num(to_mm(ay)) + " mm";
}

struct RawCandidate {
  std::string field;  // where it came from, for messages
  double ax = 0, ay = 0;
  std::optional<double> bx, by;
};

}  // namespace

ExploreSpace parse_space(const std::string& toml_text, const std::string& origin,
                         const std::string& base_dir) {
  const toml::table root =
      detail::parse_toml(toml_text, origin, {"explore", "candidates"}, "[explore] or [candidates]");

  ExploreSpace s;
  s.origin = origin;
  const auto* head = root.get("explore");
  if (!head || !head->as_table())
    throw InputError("[explore]", "(missing)",
                     "a table [explore] with model, case, budget_runs, target_width_pp");
  detail::TableReader r(head->as_table(), "explore");
  s.model = r.string("model").value_or("");
  if (s.model.empty())
    throw InputError("explore.model", "(missing)", "the name of a model (sift fit --list-models)");
  const auto rel = r.string("case");
  if (!rel || rel->empty())
    throw InputError("explore.case", "(missing)", "the path of the template case file");
  s.case_path = resolve(base_dir, *rel);
  s.data_patterns = r.strings("data").value_or(std::vector<std::string>{});
  s.budget_runs = static_cast<int>(*r.integer("budget_runs", 0, 1000, true));
  s.target_width_pp = *r.number("target_width_pp", 0, 100, true, true, false);
  s.criterion = r.choice("criterion", {"widest_class_interval"}, "widest_class_interval");
  s.end_time_s = r.number("end_time_s", 0, 1e6, false, true, false);
  s.steady_from_s = r.number("steady_from_s", 0, 1e6, false, false, true);
  if (auto v = r.integer("seed", 0, std::numeric_limits<std::int64_t>::max(), false))
    s.seed = static_cast<std::uint64_t>(*v);
  s.feed_per_width = r.choice("feed_rate", {"case", "per-width"}, "case") == "per-width";
  r.reject_unknown();

  // The template, with the run overrides written into its text (so that every run's case file is the
  // whole truth about the run).
  Case c;
  std::string text;
  {
    std::ifstream in(s.case_path, std::ios::binary);
    if (!in)
      throw InputError("explore.case", "\"" + *rel + "\"", "a readable case file (" + s.case_path + ")");
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  try {
    c = parse_case(text, s.case_path);
  } catch (const InputError& e) {
    throw InputError("explore.case (" + s.case_path + ")", e.what(), "a valid case file");
  }
  const double end = s.end_time_s.value_or(c.run.end_time_s);
  const double steady = s.steady_from_s.value_or(c.run.steady_from_s);
  if (steady >= end) {
    if (s.steady_from_s)
      throw InputError("explore.steady_from_s", fmt_num(steady), "[0, end_time_s = " + fmt_num(end) + ")");
    throw InputError(
        "explore.end_time_s", fmt_num(end),
        "(steady_from_s = " + fmt_num(steady) + " of the case, 1e+06]; or set explore.steady_from_s");
  }
  std::vector<std::pair<std::string, std::string>> keys;
  if (s.end_time_s) keys.emplace_back("end_time_s", exact_text(*s.end_time_s));
  if (s.steady_from_s) keys.emplace_back("steady_from_s", exact_text(*s.steady_from_s));
  if (s.seed) keys.emplace_back("seed", std::to_string(*s.seed));
  s.case_text = with_run_keys(text, keys);
  try {
    s.base = parse_case(s.case_text, s.case_path + " (with the [explore] run overrides)");
  } catch (const InputError& e) {
    throw InputError("explore.case (" + s.case_path + ")", e.what(),
                     "a case whose [run] keys are written one per line (the overrides are written into it)");
  }
  if (s.base.run.end_time_s != end || s.base.run.steady_from_s != steady ||
      (s.seed && s.base.run.seed != *s.seed))
    throw InputError("explore.case (" + s.case_path + ")", "(a [run] the overrides cannot rewrite)",
                     "a case whose [run] keys are written one per line");

  // Data: files, or patterns.
  std::set<std::string> seen;
  for (std::size_t k = 0; k < s.data_patterns.size(); ++k)
    for (auto& f : expand(s.data_patterns[k], resolve(base_dir, s.data_patterns[k]), k))
      if (seen.insert(f).second) s.data.push_back(f);

  // Candidates.
  const auto* cnode = root.get("candidates");
  if (!cnode || !cnode->as_table())
    throw InputError("[candidates]", "(missing)",
                     "a table [candidates] with designs = [...] or aperture_x_mm, aperture_y_mm and points");
  const auto* ct = cnode->as_table();
  // The list is read on its own below; the reader checks the other keys (and that nothing else is there).
  toml::table rest = *ct;
  rest.erase("designs");
  detail::TableReader cr(&rest, "candidates");
  if (cr.present("open_area") && rest.get("open_area")->is_string()) {
    const auto v = cr.string("open_area");
    if (*v != "case")
      throw InputError("candidates.open_area", "\"" + *v + "\"", "a number in (0, 1) or \"case\"");
  } else if (auto v = cr.number("open_area", 0, 1, false, true, true)) {
    s.open_area = *v;
    s.open_area_from_case = false;
  }
  if (s.open_area_from_case) s.open_area = s.base.design.open_area();

  std::vector<RawCandidate> raw;
  const bool has_grid = cr.present("aperture_x_mm") || cr.present("aperture_y_mm") || cr.present("points");
  if (ct->contains("designs")) {
    if (has_grid)
      throw InputError("candidates.designs", "(with a grid)",
                       "either designs = [...] or a grid (aperture_x_mm, aperture_y_mm, points), not both");
    const auto* arr = ct->get("designs")->as_array();
    if (!arr || arr->empty())
      throw InputError("candidates.designs", arr ? "(empty)" : "(not an array)",
                       "a non-empty array of tables {aperture_x_mm, aperture_y_mm[, bar_x_mm, bar_y_mm]}");
  } else if (has_grid) {
    s.grid = true;
  } else {
    throw InputError(
        "[candidates]", "(no candidates)",
        "designs = [...] or a grid: aperture_x_mm = [lo, hi], aperture_y_mm = [lo, hi], points = n");
  }
  if (s.grid) {
    // The grid's apertures hold what the case file's keys hold.
    auto range = [&](const char* key) { return cr.bounds(key, case_key("deck", key).range); };
    const auto [xl, xh] = range("aperture_x_mm");
    const auto [yl, yh] = range("aperture_y_mm");
    const int n = static_cast<int>(*cr.integer("points", 2, 100, true));
    auto axis = [n](double lo, double hi) {
      std::vector<double> v;
      if (lo == hi) return std::vector<double>{lo};
      for (int i = 0; i < n; ++i) v.push_back(i == n - 1 ? hi : lo + (hi - lo) * i / (n - 1));
      return v;
    };
    for (double x : axis(xl, xh))
      for (double y : axis(yl, yh))
        raw.push_back({"candidates (grid point a_x " + fmt_num(x) + " mm, a_y " + fmt_num(y) + " mm)",
                       from_mm(x), from_mm(y), std::nullopt, std::nullopt});
  } else {
    const auto* arr = ct->get("designs")->as_array();
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const std::string field = "candidates.designs[" + std::to_string(k) + "]";
      const auto* t = arr->get(k)->as_table();
      if (!t)
        throw InputError(field, "(not a table)",
                         "{aperture_x_mm = ..., aperture_y_mm = ...[, bar_x_mm, bar_y_mm]}");
      detail::TableReader dr(t, field);
      RawCandidate rc;
      rc.field = field;
      // A candidate's apertures and bars hold what the case file's keys hold.
      auto deck_key = [&](const char* key, bool required) {
        return dr.number(key, case_key("deck", key).range, required);
      };
      rc.ax = from_mm(*deck_key("aperture_x_mm", true));
      rc.ay = from_mm(*deck_key("aperture_y_mm", true));
      if (auto b = deck_key("bar_x_mm", false)) rc.bx = from_mm(*b);
      if (auto b = deck_key("bar_y_mm", false)) rc.by = from_mm(*b);
      dr.reject_unknown();
      raw.push_back(rc);
    }
  }
  cr.reject_unknown();
  if (raw.size() > 10000)
    throw InputError("[candidates]", std::to_string(raw.size()) + " designs", "at most 10000 candidates");

  std::multimap<double, std::size_t> by_aperture_x;  // the candidates so far by a_x (m): index
  for (std::size_t k = 0; k < raw.size(); ++k) {
    const auto& rc = raw[k];
    ExploreCandidate cand;
    cand.name = "c" + std::to_string(k + 1);
    cand.bars_given = rc.bx && rc.by;
    cand.design = explore_design(s, rc.ax, rc.ay, rc.bx, rc.by);
    if (!s.base.design.name.empty()) cand.design.name = s.base.design.name + "-" + cand.name;
    // A design listed twice (within a relative 1e-9): only the earlier candidates of about the same a_x
    // are compared (by_aperture_x), not all of them: a grid of 100 x 100 points would otherwise make 5e7
    // comparisons.
    auto same = [](double p, double q) {
      return std::abs(p - q) <= 1e-9 * std::max(std::abs(p), std::abs(q));
    };
    const auto& b = cand.design;
    for (auto it = by_aperture_x.lower_bound(b.aperture_x * (1 - 2e-9));
         it != by_aperture_x.end() && it->first <= b.aperture_x * (1 + 2e-9); ++it) {
      const ExploreCandidate& other = s.candidates[it->second];
      const auto& a = other.design;
      if (same(a.aperture_x, b.aperture_x) && same(a.aperture_y, b.aperture_y) && same(a.bar_x, b.bar_x) &&
          same(a.bar_y, b.bar_y))
        throw InputError(rc.field, design_text(rc.ax, rc.ay),
                         "a design not listed before (the same as " + other.name + ")");
    }
    if (cand.design.pitch_y() > cand.design.length)
      throw InputError(rc.field,
                       design_text(rc.ax, rc.ay) + " (bar_y " + fmt_num(to_mm(cand.design.bar_y)) + " mm)",
                       "a design with at least one aperture along the deck: a_y + b_y <= length_mm = " +
                           fmt_num(to_mm(cand.design.length)));
    cand.feed = s.base.feed;
    std::optional<double> rate;
    if (s.feed_per_width) {
      cand.feed.mass_rate_kg_s *= cand.design.width / s.base.design.width;
      rate = cand.feed.mass_rate_kg_s;
    }
    const std::string comment =
        "sift explore: candidate " + cand.name + " of " + origin + " (" + design_text(rc.ax, rc.ay) + ")";
    try {
      cand.case_text = case_text_with_design(s.case_text, cand.design, rate, comment);
    } catch (const std::exception& e) {  // the rewritten case does not load: a value out of the case's ranges
      throw InputError(rc.field,
                       design_text(rc.ax, rc.ay) + " (bars " + fmt_num(to_mm(cand.design.bar_x)) + ", " +
                           fmt_num(to_mm(cand.design.bar_y)) + " mm, width " +
                           fmt_num(to_mm(cand.design.width)) + " mm)",
                       std::string("a design the case accepts: ") + e.what());
    }
    by_aperture_x.emplace(cand.design.aperture_x, s.candidates.size());
    s.candidates.push_back(std::move(cand));
  }
  return s;
}

ExploreSpace load_space(const std::string& path) {
  return parse_space(detail::read_toml_file(path, "space file"), path, fs::path(path).parent_path().string());
}

}  // namespace sift::core
