// The designs a goal's constraints give; the goal file is read by the input/output library
// (docs/architecture.md).
#include "sift/core/goal.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"

namespace sift::core {
namespace {

using detail::fmt_num;
using units::to_mm;

std::string mm(double m) {
  return fmt_num(to_mm(m));
}

std::string rule_name(BarRule r) {
  return r == BarRule::kProportional ? "\"proportional\"" : "\"kept-side\"";
}

}  // namespace

BarFactors bar_factors(const Goal& g) {
  const auto& base = g.base.design;
  if (g.bar_rule == BarRule::kProportional) {
    const double f = 1.0 / std::sqrt(g.open_area) - 1.0;
    return {f, f};
  }
  // Kept side: the case's bar; the other side's bar gives the open area with the kept pitch.
  const bool x_kept = g.keep_side == 'x';
  const double a_k = g.keep_aperture, b_k = x_kept ? base.bar_x : base.bar_y;
  const double free = a_k / (g.open_area * (a_k + b_k)) - 1.0;
  return x_kept ? BarFactors{b_k / a_k, free} : BarFactors{free, b_k / a_k};
}

ScreenDesign goal_design(const Goal& g, double aperture_x, double aperture_y) {
  ScreenDesign d = g.base.design;
  if (!d.name.empty()) d.name += "-optimized";
  const auto f = bar_factors(g);
  d.aperture_x = aperture_x;
  d.aperture_y = aperture_y;
  d.bar_x = f.x * aperture_x;
  d.bar_y = f.y * aperture_y;
  // The kept side's bar is the case's exactly (not through its factor, which would round).
  if (g.bar_rule == BarRule::kKeptSide) {
    if (g.keep_side == 'x')
      d.bar_x = g.base.design.bar_x;
    else
      d.bar_y = g.base.design.bar_y;
  }
  d.width = periodic_width(g.base.design.width, d.pitch_x());
  return d;
}

Feed goal_feed(const Goal& g, const ScreenDesign& design) {
  Feed f = g.base.feed;
  if (g.feed_rate == FeedRateRule::kPerWidth) f.mass_rate_kg_s *= design.width / g.base.design.width;
  return f;
}

FeasibleBox feasible_box(const Goal& g) {
  const auto f = bar_factors(g);
  FeasibleBox box;
  const std::string rule = "bar_rule = " + rule_name(g.bar_rule);
  if (g.bar_rule == BarRule::kKeptSide && !((g.keep_side == 'x' ? f.y : f.x) > 0)) {
    const double a_k = g.keep_aperture,
                 p_k = a_k + (g.keep_side == 'x' ? g.base.design.bar_x : g.base.design.bar_y);
    throw InputError("constraints.open_area", fmt_num(g.open_area),
                     "below " + fmt_num(a_k / p_k) + " with " + rule + ": the kept side's pitch (" + mm(a_k) +
                         " mm aperture, " + mm(p_k - a_k) + " mm bar, the case's) leaves no more open");
  }
  for (char side : {'x', 'y'}) {
    const double factor = side == 'x' ? f.x : f.y;
    const ApertureRange& given = side == 'x' ? g.aperture_x : g.aperture_y;
    ApertureRange& out = side == 'x' ? box.x : box.y;
    bool& free = side == 'x' ? box.x_free : box.y_free;
    const std::string sd(1, side);
    if (g.keep_side == side) {
      const double bar = g.bar_rule == BarRule::kKeptSide
                             ? (side == 'x' ? g.base.design.bar_x : g.base.design.bar_y)
                             : factor * g.keep_aperture;
      if (bar < g.min_bar * (1 - 1e-12))
        throw InputError("constraints.min_bar_mm", mm(g.min_bar),
                         "at most " + mm(bar) + " mm: the kept side's bar b_" + sd + " at aperture_" + sd +
                             " = " + mm(g.keep_aperture) +
                             " mm with constraints.open_area = " + fmt_num(g.open_area) + " and " + rule);
      out = {g.keep_aperture, g.keep_aperture};
      free = false;
      continue;
    }
    // b = factor a >= min_bar  <=>  a >= min_bar / factor.
    const double lo = std::max(given.lo, g.min_bar / factor);
    if (lo > given.hi * (1 + 1e-12)) {
      const double ratio = g.min_bar / given.hi;
      double oa_max;
      if (g.bar_rule == BarRule::kProportional) {
        oa_max = 1.0 / ((1 + ratio) * (1 + ratio));
      } else {
        const double a_k = g.keep_aperture;
        const double p_k = a_k + (g.keep_side == 'x' ? g.base.design.bar_x : g.base.design.bar_y);
        oa_max = a_k / (p_k * (1 + ratio));
      }
      throw InputError(
          "constraints.min_bar_mm", mm(g.min_bar),
          "at most " + mm(factor * given.hi) + " mm with constraints.open_area = " + fmt_num(g.open_area) +
              " (" + rule + " makes every bar b_" + sd + " " + fmt_num(factor) + " x a_" + sd +
              ", and constraints.aperture_" + sd + "_mm reaches " + mm(given.hi) +
              " mm), or constraints.open_area at most " + fmt_num(oa_max) + " for this min_bar_mm");
    }
    out = {std::min(lo, given.hi), given.hi};
    free = out.lo < out.hi;
  }
  if (!box.x_free && !box.y_free)
    throw InputError("constraints", "(no aperture side left to search)",
                     "at least one side not kept with a range lo < hi (after min_bar_mm: aperture_x_mm [" +
                         mm(box.x.lo) + ", " + mm(box.x.hi) + "], aperture_y_mm [" + mm(box.y.lo) + ", " +
                         mm(box.y.hi) + "])");
  return box;
}

}  // namespace sift::core
