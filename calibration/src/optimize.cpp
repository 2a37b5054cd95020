#include "sift/calibration/optimize.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <sstream>

#include "sift/calibration/fit_file.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/process_models/partition.hpp"

namespace sift::calibration {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPenalty = 1e3;  // outer objective of a shape at which the target cannot be met, + shortfall
constexpr double kNoEp = 1e2;     // Ep (mm) of a shape whose partition does not bracket 0.25 or 0.75
constexpr double kUTol = 1e-11;   // m: bracket width at which the inner bisection stops

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

/// What the search needs from one prediction.
struct Metrics {
  double ax = 0, ay = 0;
  double d50 = kNaN, ep = kNaN;  // m
  double gap = 0;                // d50 - target (m); +-1 m when the partition does not bracket 0.5
  double misplaced = 0;          // fraction of the near-size class passing
  double recovery = 0;
};

/// Where the inner search looks: a ray of fixed shape ratio (u = a_x, a_y = r u), or one free side with
/// the other fixed (u = the free side).
struct Path {
  enum Mode { kRay, kXFree, kYFree } mode = kRay;
  double r = 1, fixed = 0;
  double lo = 0, hi = 0;  // range of u
  std::pair<double, double> at(double u) const {
    switch (mode) {
      case kRay:
        return {u, r * u};
      case kXFree:
        return {u, fixed};
      case kYFree:
      default:
        return {fixed, u};
    }
  }
};

struct Inner {
  bool met = false;
  Metrics at;
  double objective = kInf;  // what the outer search minimises
  double shortfall = kInf;  // not met: how far from meeting (mm of d50, or % points misplaced)
};

class Search {
 public:
  Search(const core::Goal& g, const CalibratedModel& m) : g_(g), m_(m), box_(core::feasible_box(g)) {
    diameters_ = g.base.feed.diameters();
  }

  const core::FeasibleBox& box() const { return box_; }
  int evaluations() const { return evaluations_; }

  Metrics eval(double ax, double ay) {
    ++evaluations_;
    const auto design = core::goal_design(g_, ax, ay);
    const auto feed = core::goal_feed(g_, design);
    const auto p = m_.model.predict(design, feed, m_.theta, g_.base.run.segments);
    Metrics out;
    out.ax = ax;
    out.ay = ay;
    const auto e = p.partition_to_oversize();
    const auto s = process_models::summarize_partition(diameters_, e);
    out.d50 = s.d50;
    out.ep = s.ep;
    if (std::isfinite(s.d50))
      out.gap = s.d50 - g_.d50;
    else
      out.gap = e.front() > 0.5 ? -1.0 : 1.0;  // nothing reaches 50 % passing: too small; all do: too large
    out.misplaced = p.classes[g_.near_class].fraction_passing;
    out.recovery = undersize_recovery(p, feed, g_.undersize_classes);
    // What the model reaches, for the message when the target is out of reach.
    if (std::isfinite(s.d50)) {
      d50_min_ = std::min(d50_min_, s.d50);
      d50_max_ = std::max(d50_max_, s.d50);
    } else {
      (out.gap < 0 ? below_ : above_) = true;
    }
    if (out.misplaced < least_misplaced_.misplaced || evaluations_ == 1) least_misplaced_ = out;
    return out;
  }

  /// The target along one path: a scan of `grid` points, then bisection of the bracket.
  Inner inner(const Path& path, int grid) {
    std::vector<double> u(grid);
    std::vector<Metrics> m(grid);
    for (int k = 0; k < grid; ++k) {
      u[k] = grid == 1 ? path.lo : path.lo + (path.hi - path.lo) * k / (grid - 1);
      if (k == grid - 1) u[k] = path.hi;
      const auto [ax, ay] = path.at(u[k]);
      m[k] = eval(ax, ay);
    }
    Inner res;
    if (g_.target == core::GoalTarget::kD50) {
      int k0 = -1;
      for (int k = 0; k < grid && k0 < 0; ++k) {
        if (m[k].gap == 0) {
          res.met = true;
          res.at = m[k];
          break;
        }
        if (k + 1 < grid && (m[k].gap < 0) != (m[k + 1].gap < 0)) k0 = k;
      }
      if (!res.met && k0 < 0) {
        for (const auto& x : m) res.shortfall = std::min(res.shortfall, core::units::to_mm(std::abs(x.gap)));
        res.objective = kPenalty + res.shortfall;
        return res;
      }
      if (!res.met) {
        double a = u[k0], b = u[k0 + 1];
        Metrics ma = m[k0], best = std::abs(m[k0].gap) < std::abs(m[k0 + 1].gap) ? m[k0] : m[k0 + 1];
        while (b - a > kUTol) {
          const double c = 0.5 * (a + b);
          const auto [ax, ay] = path.at(c);
          const Metrics mc = eval(ax, ay);
          if (std::abs(mc.gap) < std::abs(best.gap)) best = mc;
          if (mc.gap == 0) break;
          if ((mc.gap < 0) == (ma.gap < 0)) {
            a = c;
            ma = mc;
          } else {
            b = c;
          }
        }
        res.at = best;
        // A sign change across a jump of the partition (not a root): not met at this shape.
        res.met = std::abs(best.gap) <= 1e-9;
        if (!res.met) {
          res.shortfall = core::units::to_mm(std::abs(best.gap));
          res.objective = kPenalty + res.shortfall;
          return res;
        }
      }
      res.shortfall = 0;
      res.objective = std::isfinite(res.at.ep) ? core::units::to_mm(res.at.ep) : kNoEp;
      return res;
    }
    // Recovery: the largest size whose misplaced share is within the limit.
    int k_ok = -1;
    for (int k = grid - 1; k >= 0 && k_ok < 0; --k)
      if (m[k].misplaced <= g_.max_misplaced) k_ok = k;
    if (k_ok < 0) {
      for (const auto& x : m)
        res.shortfall = std::min(res.shortfall, 100.0 * (x.misplaced - g_.max_misplaced));
      res.objective = kPenalty + res.shortfall;
      return res;
    }
    Metrics ok = m[k_ok];
    if (k_ok + 1 < grid) {
      double a = u[k_ok], b = u[k_ok + 1];
      while (b - a > kUTol) {
        const double c = 0.5 * (a + b);
        const auto [ax, ay] = path.at(c);
        const Metrics mc = eval(ax, ay);
        if (mc.misplaced <= g_.max_misplaced) {
          a = c;
          ok = mc;
        } else {
          b = c;
        }
      }
    }
    res.met = true;
    res.at = ok;
    res.shortfall = 0;
    res.objective = -100.0 * ok.recovery;
    return res;
  }

  /// The ray of shape ratio r = a_y / a_x, clipped to the feasible box.
  Path ray(double r) const {
    Path p;
    p.mode = Path::kRay;
    p.r = r;
    p.lo = std::max(box_.x.lo, box_.y.lo / r);
    p.hi = std::min(box_.x.hi, box_.y.hi / r);
    if (p.lo > p.hi) p.lo = p.hi = 0.5 * (p.lo + p.hi);  // rounding at the ends of the range of r
    return p;
  }

  [[noreturn]] void out_of_reach() const {
    using core::units::to_mm;
    if (g_.target == core::GoalTarget::kD50) {
      std::string reach;
      if (d50_min_ <= d50_max_)
        reach = "[" + num(to_mm(d50_min_)) + ", " + num(to_mm(d50_max_)) + "] mm";
      else
        reach = "no d50 within the classes";
      if (below_) reach += "; smaller apertures put every class above 50 % to the oversize";
      if (above_) reach += "; larger ones pass more than 50 % of every class";
      throw core::InputError("goal.d50_mm", num(to_mm(g_.d50)),
                             "what the model reaches within the constraints: " + reach + " (aperture_x " +
                                 box_range(box_.x) + " mm, aperture_y " + box_range(box_.y) + " mm)");
    }
    const auto& l = least_misplaced_;
    throw core::InputError("goal.max_misplaced_percent", num(100.0 * g_.max_misplaced),
                           "at least " + num(100.0 * l.misplaced) +
                               " %: the least the model lets pass of the " + num(to_mm(g_.near_size)) +
                               " mm class within the constraints (at a_x = " + num(to_mm(l.ax)) +
                               " mm, a_y = " + num(to_mm(l.ay)) + " mm)");
  }

 private:
  static std::string box_range(const core::ApertureRange& r) {
    return "[" + num(core::units::to_mm(r.lo)) + ", " + num(core::units::to_mm(r.hi)) + "]";
  }

  const core::Goal& g_;
  const CalibratedModel& m_;
  core::FeasibleBox box_;
  std::vector<double> diameters_;
  int evaluations_ = 0;
  double d50_min_ = kInf, d50_max_ = -kInf;
  bool below_ = false, above_ = false;
  Metrics least_misplaced_;
};

/// The outer search over x = ln(a_y / a_x), both sides free.
struct Outer {
  Search* search = nullptr;
  Inner best;
  double best_x = 0;
  bool any = false;
  static double objective(const std::vector<double>& x, std::vector<double>& grad, void* data) {
    (void)grad;  // derivative-free algorithms only
    auto* self = static_cast<Outer*>(data);
    const Inner in = self->search->inner(self->search->ray(std::exp(x[0])), 17);
    if (!self->any || in.objective < self->best.objective) {
      self->best = in;
      self->best_x = x[0];
      self->any = true;
    }
    return in.objective;
  }
};

double logit(double f) {
  return std::log(f / (1 - f));
}
double logistic(double x) {
  return 1 / (1 + std::exp(-x));
}

}  // namespace

CalibratedModel load_calibrated_model(const std::string& fit_path) {
  CalibratedModel c;
  c.fit_path = fit_path;
  const auto fitted = read_fit_file(fit_path);
  c.model = process_models::find_model(fitted.model);
  c.theta = parameter_vector(c.model, fitted, fit_path);
  c.cov = parameter_covariance(c.model, fitted, fit_path);
  c.domain = fitted.domain;
  c.discrepancy = fitted.discrepancy;
  process_models::check_parameters(c.model.parameters, c.theta);
  return c;
}

double undersize_recovery(const core::PassingResult& p, const core::Feed& feed, std::size_t classes) {
  double passed = 0, total = 0;
  for (std::size_t k = 0; k < classes && k < p.classes.size(); ++k) {
    passed += feed.classes[k].mass_fraction * p.classes[k].fraction_passing;
    total += feed.classes[k].mass_fraction;
  }
  return total > 0 ? passed / total : kNaN;
}

Band recovery_band(const CalibratedModel& m, const core::ScreenDesign& design, const core::Feed& feed,
                   int segments, std::size_t classes) {
  auto recovery = [&](std::span<const double> theta) {
    return undersize_recovery(m.model.predict(design, feed, theta, segments), feed, classes);
  };
  const double r0 = recovery(m.theta);
  Band b{r0, r0, r0};
  const std::size_t k = m.theta.size();
  bool usable = m.cov.working.size() == k * k && k > 0 && std::isfinite(m.cov.t);
  for (double c : m.cov.working) usable = usable && std::isfinite(c);
  constexpr double kEdge = 1e-12;  // as predict_with_bands: a structural 0 or 1 has the point as its band
  if (!usable || !(r0 > kEdge && r0 < 1 - kEdge)) return b;
  std::vector<double> grad(k);
  for (std::size_t j = 0; j < k; ++j) {
    const auto& pd = m.model.parameters[j];
    std::vector<double> tp = m.theta, tm = m.theta;
    double h;
    if (pd.log_scale) {
      h = 1e-4;
      tp[j] = m.theta[j] * std::exp(h);
      tm[j] = m.theta[j] * std::exp(-h);
    } else {
      h = 1e-4 * (pd.upper - pd.lower);
      tp[j] = m.theta[j] + h;
      tm[j] = m.theta[j] - h;
    }
    const double rp = recovery(tp), rm = recovery(tm);
    if (!(rp > 0 && rp < 1 && rm > 0 && rm < 1)) return Band{r0, kNaN, kNaN};
    grad[j] = (logit(rp) - logit(rm)) / (2 * h);
  }
  double v = 0;
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t c = 0; c < k; ++c) v += grad[a] * m.cov.working[a * k + c] * grad[c];
  const double sd = v > 0 ? std::sqrt(v) : 0.0;
  const double x = logit(r0);
  return Band{r0, logistic(x - m.cov.t * sd), logistic(x + m.cov.t * sd)};
}

OptimizeResult optimize_design(const core::Goal& goal, const CalibratedModel& model) {
  const auto t0 = std::chrono::steady_clock::now();
  Search search(goal, model);
  const auto& box = search.box();
  OptimizeResult out;
  out.two_sides = box.x_free && box.y_free;
  const std::string inner = goal.target == core::GoalTarget::kD50
                                ? "scan and bisection for d50 = target"
                                : "scan and bisection for the largest size within the misplaced limit";
  Inner best;
  if (out.two_sides) {
    // The shape: ln r over the box's range of shape ratios.
    const double xlo = std::log(box.y.lo / box.x.hi), xhi = std::log(box.y.hi / box.x.lo);
    Outer outer;
    outer.search = &search;
    std::vector<double> x{0.5 * (xlo + xhi)};
    double f = 0;
    {
      nlopt::opt global(nlopt::GN_DIRECT_L, 1);
      global.set_lower_bounds({xlo});
      global.set_upper_bounds({xhi});
      global.set_min_objective(&Outer::objective, &outer);
      global.set_maxeval(100);
      try {
        global.optimize(x, f);
      } catch (const nlopt::roundoff_limited&) {
      } catch (const std::runtime_error&) {
      }
    }
    {
      nlopt::opt local(nlopt::LN_SBPLX, 1);
      local.set_lower_bounds({xlo});
      local.set_upper_bounds({xhi});
      local.set_min_objective(&Outer::objective, &outer);
      local.set_xtol_abs(1e-7);
      local.set_maxeval(120);
      local.set_initial_step(std::vector<double>{0.02 * (xhi - xlo)});
      x = {outer.best_x};
      try {
        local.optimize(x, f);
      } catch (const nlopt::roundoff_limited&) {
      } catch (const std::runtime_error&) {
      }
    }
    best = outer.best;
    // The ends of the curve on which the target is met lie on the box's edges, where a ray search can
    // only approach them (the ray whose root is exactly at the box's side): each edge is searched as a
    // path of its own, one side free, and wins when it does better.
    for (const bool x_fixed : {true, false}) {
      for (const bool upper : {false, true}) {
        Path p;
        p.mode = x_fixed ? Path::kYFree : Path::kXFree;
        const auto& fixed = x_fixed ? box.x : box.y;
        const auto& range = x_fixed ? box.y : box.x;
        p.fixed = upper ? fixed.hi : fixed.lo;
        p.lo = range.lo;
        p.hi = range.hi;
        const Inner e = search.inner(p, 33);
        if (e.met && (!best.met || e.objective < best.objective)) best = e;
      }
    }
    out.algorithm =
        "NLopt GN_DIRECT_L then LN_SBPLX over ln(a_y/a_x) (" +
        std::string(goal.target == core::GoalTarget::kD50 ? "minimising Ep" : "maximising recovery") +
        ") and the box's four edges; per shape: " + inner;
  } else {
    Path p;
    if (box.x_free) {
      p.mode = Path::kXFree;
      p.fixed = box.y.lo;
      p.lo = box.x.lo;
      p.hi = box.x.hi;
    } else {
      p.mode = Path::kYFree;
      p.fixed = box.x.lo;
      p.lo = box.y.lo;
      p.hi = box.y.hi;
    }
    best = search.inner(p, 65);
    out.algorithm = std::string("one free side (a_") + (box.x_free ? "x" : "y") + "): " + inner;
  }
  if (!best.met) search.out_of_reach();

  out.evaluations = search.evaluations();
  out.design = core::goal_design(goal, best.at.ax, best.at.ay);
  out.feed = core::goal_feed(goal, out.design);
  const int segments = goal.base.run.segments;
  out.bands = predict_with_bands(model.model, model.theta, model.cov, out.design, out.feed, segments);
  if (goal.target == core::GoalTarget::kD50) {
    out.target = out.bands.d50;
  } else {
    out.target = recovery_band(model, out.design, out.feed, segments, goal.undersize_classes);
    out.misplaced = out.bands.classes[goal.near_class].passing;
  }
  if (!model.domain.empty()) {
    out.domain = check_domain(model.domain, model.model, model.theta, out.design, out.feed, segments);
    if (model.discrepancy.available()) {
      auto t = total_bands(out.bands, model.discrepancy, out.domain->distance_spans);
      if (t.has_bands) out.total = std::move(t);
    }
  }
  if (out.total) {
    if (goal.target == core::GoalTarget::kD50) {
      out.target_total = out.total->d50;
    } else {
      core::PassingResult lo = out.total->prediction, hi = lo;
      for (std::size_t k = 0; k < lo.classes.size(); ++k) {
        lo.classes[k].fraction_passing = out.total->classes[k].passing.low;
        hi.classes[k].fraction_passing = out.total->classes[k].passing.high;
      }
      out.target_total = {out.target.value, undersize_recovery(lo, out.feed, goal.undersize_classes),
                          undersize_recovery(hi, out.feed, goal.undersize_classes)};
      out.misplaced_total = out.total->classes[goal.near_class].passing;
    }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sift::calibration
