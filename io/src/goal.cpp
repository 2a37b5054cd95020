#include "sift/io/goal.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "sift/core/case_schema.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/io/case.hpp"
#include "toml_reader.hpp"

namespace sift::core {
namespace {

using detail::describe;
using detail::fmt_num;
using units::from_mm;
using units::to_mm;

const toml::table* section(const toml::table& root, const std::string& name) {
  const auto* node = root.get(name);
  if (!node) throw InputError("[" + name + "]", "(missing)", "a table [" + name + "]");
  const auto* t = node->as_table();
  if (!t) throw InputError(name, "(not a table)", "a table [" + name + "]");
  return t;
}

std::string resolve(const std::string& base_dir, const std::string& rel) {
  const std::filesystem::path p(rel);
  return (p.is_absolute() ? p : std::filesystem::path(base_dir) / p).lexically_normal().string();
}

std::string mm(double m) {
  return fmt_num(to_mm(m));
}

// The goal's apertures and sizes hold what the case file's keys of the same quantity hold.
const KeyRange& aperture_range() {
  return case_key("deck", "aperture_x_mm").range;
}
const KeyRange& size_range() {
  return case_key("feed", "diameters_mm").range;
}

ApertureRange read_range(detail::TableReader& r, const std::string& key) {
  const auto [lo, hi] = r.bounds(key, aperture_range());
  return {from_mm(lo), from_mm(hi)};
}

// --- case text rewriting ---

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// The value text of `rest` (what follows '='): a basic string up to its closing quote, else up to '#'.
std::string value_text(const std::string& rest) {
  const std::string t = trim(rest);
  if (!t.empty() && t[0] == '"') {
    for (std::size_t k = 1; k < t.size(); ++k) {
      if (t[k] == '\\') {
        ++k;
      } else if (t[k] == '"') {
        return t.substr(0, k + 1);
      }
    }
    return t;
  }
  return trim(t.substr(0, t.find('#')));
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

bool close(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

}  // namespace

Goal parse_goal(const std::string& toml_text, const std::string& origin, const std::string& base_dir) {
  const toml::table root =
      detail::parse_toml(toml_text, origin, {"goal", "constraints"}, "[goal] or [constraints]");

  Goal g;
  g.origin = origin;

  const toml::table* gt = section(root, "goal");
  detail::TableReader r(gt, "goal");
  const auto fit = r.string("fit");
  if (!fit || fit->empty()) throw InputError("goal.fit", "(missing)", "the path of a fit file (sift fit -o)");
  g.fit_path = resolve(base_dir, *fit);
  if (!std::filesystem::is_regular_file(g.fit_path))
    throw InputError("goal.fit", g.fit_path,
                     "an existing fit file written by sift fit (relative to the goal file)");
  const auto cs = r.string("case");
  if (!cs || cs->empty()) throw InputError("goal.case", "(missing)", "the path of a case file");
  g.case_path = resolve(base_dir, *cs);
  try {
    g.base = load_case(g.case_path);
  } catch (const InputError& e) {
    throw InputError("goal.case (" + g.case_path + ")", e.what(), "a valid case file");
  }
  const auto& classes = g.base.feed.classes;
  const std::string target = r.choice("target", {"d50", "recovery"}, "");
  if (target.empty()) throw InputError("goal.target", "(missing)", "\"d50\" or \"recovery\"");
  const std::vector<std::string> recovery_keys = {"cut_mm", "near_size_mm", "max_misplaced_percent"};
  if (target == "d50") {
    g.target = GoalTarget::kD50;
    for (const auto& k : recovery_keys)
      if (r.present(k))
        throw InputError("goal." + k, describe(*gt->get(k)), "only with target = \"recovery\"");
    const double v = *r.number("d50_mm", size_range(), true);
    const double lo = to_mm(classes.front().diameter), hi = to_mm(classes.back().diameter);
    if (!(v > lo && v < hi))
      throw InputError("goal.d50_mm", fmt_num(v),
                       "(" + fmt_num(lo) + ", " + fmt_num(hi) +
                           ") mm: between the case's smallest and largest class (d50 is interpolated between "
                           "classes)");
    g.d50 = from_mm(v);
  } else {
    g.target = GoalTarget::kRecovery;
    if (r.present("d50_mm"))
      throw InputError("goal.d50_mm", describe(*gt->get("d50_mm")), "only with target = \"d50\"");
    const double cut = *r.number("cut_mm", size_range(), true);
    g.cut = from_mm(cut);
    g.undersize_classes = 0;
    while (g.undersize_classes < classes.size() && classes[g.undersize_classes].diameter < g.cut)
      ++g.undersize_classes;
    if (g.undersize_classes == 0)
      throw InputError("goal.cut_mm", fmt_num(cut),
                       "above the case's smallest class, " + mm(classes.front().diameter) +
                           " mm (the undersize is the classes below the cut)");
    const double near = *r.number("near_size_mm", size_range(), true);
    std::string list;
    bool found = false;
    for (std::size_t k = 0; k < classes.size(); ++k) {
      list += (list.empty() ? "" : ", ") + mm(classes[k].diameter);
      if (std::abs(to_mm(classes[k].diameter) - near) <= 1e-9 * near) {
        g.near_class = k;
        found = true;
      }
    }
    if (!found)
      throw InputError("goal.near_size_mm", fmt_num(near), "one of the case's feed classes: " + list + " mm");
    if (near < cut)
      throw InputError(
          "goal.near_size_mm", fmt_num(near),
          "a class at or above goal.cut_mm = " + fmt_num(cut) + " mm (a near-size oversize class)");
    g.near_size = classes[g.near_class].diameter;
    g.max_misplaced = *r.number("max_misplaced_percent", 0, 100, true, false, true) / 100.0;
  }
  r.reject_unknown();

  const toml::table* ct = section(root, "constraints");
  detail::TableReader c(ct, "constraints");
  const std::string keep = c.choice("keep_aperture", {"x", "y"}, "");
  g.keep_side = keep.empty() ? 0 : keep[0];
  if (auto v = c.number("keep_aperture_mm", aperture_range(), false)) {
    if (!g.keep_side)
      throw InputError("constraints.keep_aperture_mm", fmt_num(*v),
                       "only with keep_aperture = \"x\" or \"y\"");
    g.keep_aperture = from_mm(*v);
  } else if (g.keep_side) {
    g.keep_aperture = g.keep_side == 'x' ? g.base.design.aperture_x : g.base.design.aperture_y;
  }
  for (char side : {'x', 'y'}) {
    const std::string key = std::string("aperture_") + side + "_mm";
    ApertureRange& range = side == 'x' ? g.aperture_x : g.aperture_y;
    if (g.keep_side == side) {
      if (c.present(key)) {
        const auto given = read_range(c, key);
        if (g.keep_aperture < given.lo * (1 - 1e-12) || g.keep_aperture > given.hi * (1 + 1e-12))
          throw InputError("constraints.keep_aperture_mm", mm(g.keep_aperture),
                           "inside constraints." + key + " = [" + mm(given.lo) + ", " + mm(given.hi) + "]");
      }
      range = {g.keep_aperture, g.keep_aperture};
    } else {
      if (!c.present(key))
        throw InputError("constraints." + key, "(missing)",
                         "[lo, hi] in mm, each in " + format_range(aperture_range()) + ", lo <= hi");
      range = read_range(c, key);
    }
  }
  if (c.present("open_area") && ct->get("open_area")->is_string()) {
    const auto s = c.string("open_area");
    if (*s != "case")
      throw InputError("constraints.open_area", "\"" + *s + "\"", "a number in (0, 1) or \"case\"");
    g.open_area_from_case = true;
  } else if (auto v = c.number("open_area", 0, 1, false, true, true)) {
    g.open_area = *v;
  } else {
    g.open_area_from_case = true;
  }
  if (g.open_area_from_case) g.open_area = g.base.design.open_area();
  g.min_bar = from_mm(c.number("min_bar_mm", 0, 1000, false).value_or(0.0));
  const std::string rule = c.choice("bar_rule", {"proportional", "kept-side"}, "proportional");
  g.bar_rule = rule == "kept-side" ? BarRule::kKeptSide : BarRule::kProportional;
  if (g.bar_rule == BarRule::kKeptSide && !g.keep_side)
    throw InputError("constraints.bar_rule", "\"kept-side\"",
                     "\"proportional\" without keep_aperture (\"kept-side\" keeps the bar of the kept side)");
  const std::string feed = c.choice("feed_rate", {"case", "per-width"}, "case");
  g.feed_rate = feed == "per-width" ? FeedRateRule::kPerWidth : FeedRateRule::kCase;
  c.reject_unknown();

  (void)feasible_box(g);  // infeasible constraints are errors of the goal file
  return g;
}

Goal load_goal(const std::string& path) {
  return parse_goal(detail::read_toml_file(path, "goal file"), path,
                    std::filesystem::path(path).parent_path().string());
}

std::string case_text_with_design(const std::string& case_text, const ScreenDesign& design,
                                  std::optional<double> feed_rate_kg_s, const std::string& comment) {
  struct Replacement {
    std::string section, key, value;
    bool done = false;
  };
  std::vector<Replacement> rep = {
      {"deck", "aperture_x_mm", number_text(to_mm(design.aperture_x))},
      {"deck", "aperture_y_mm", number_text(to_mm(design.aperture_y))},
      {"deck", "bar_x_mm", number_text(to_mm(design.bar_x))},
      {"deck", "bar_y_mm", number_text(to_mm(design.bar_y))},
      {"deck", "width_mm", number_text(to_mm(design.width))},
  };
  if (!design.name.empty()) rep.push_back({"deck", "name", toml_string(design.name)});
  if (feed_rate_kg_s) rep.push_back({"feed", "rate_kg_s", number_text(*feed_rate_kg_s)});

  std::string out;
  std::istringstream in(comment);
  for (std::string line; std::getline(in, line);) out += line.empty() ? "#\n" : "# " + line + "\n";
  std::string section;
  std::size_t pos = 0;
  while (pos < case_text.size()) {
    auto end = case_text.find('\n', pos);
    const bool newline = end != std::string::npos;
    if (!newline) end = case_text.size();
    std::string line = case_text.substr(pos, end - pos);
    pos = end + 1;
    const std::string t = trim(line);
    if (!t.empty() && t[0] == '[') {
      const std::string name = t.substr(t.find_first_not_of('['));
      section = trim(name.substr(0, name.find(']')));
    } else if (!t.empty() && t[0] != '#') {
      const auto eq = line.find('=');
      const std::string key = eq == std::string::npos ? "" : trim(line.substr(0, eq));
      for (auto& r : rep) {
        if (r.done || r.section != section || r.key != key) continue;
        const std::string indent = line.substr(0, line.find_first_not_of(" \t"));
        line = indent + key + " = " + r.value + "  # sift optimize (was " + value_text(line.substr(eq + 1)) +
               ")";
        r.done = true;
      }
    }
    out += line;
    if (newline) out += '\n';
  }
  for (const auto& r : rep)
    if (!r.done)
      throw RuntimeFailure("sift optimize: cannot rewrite the case text: no line \"" + r.key +
                           " = ...\" in [" + r.section + "] (the case must write its keys one per line)");
  Case back;
  try {
    back = parse_case(out, "<optimized case>");
  } catch (const InputError& e) {
    throw RuntimeFailure(std::string("sift optimize: the rewritten case does not load: ") + e.what());
  }
  const auto& b = back.design;
  if (!close(b.aperture_x, design.aperture_x) || !close(b.aperture_y, design.aperture_y) ||
      !close(b.bar_x, design.bar_x) || !close(b.bar_y, design.bar_y) || !close(b.width, design.width) ||
      (!design.name.empty() && b.name != design.name) ||
      (feed_rate_kg_s && !close(back.feed.mass_rate_kg_s, *feed_rate_kg_s)))
    throw RuntimeFailure("sift optimize: the rewritten case does not read back as the design");
  return out;
}

}  // namespace sift::core
