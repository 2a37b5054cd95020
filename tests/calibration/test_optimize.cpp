// Screen design by optimisation (calibration/optimize.hpp, core/goal.hpp): shape-constant fitted to a
// noisy synthetic aperture-shape series, then goals on a base case. A d50 target is met by the model at the
// optimum (predicted again from the design, and from the case file written for it), the bars keep the
// minimum and the open area, the width is a whole number of pitches; a recovery goal keeps the misplaced
// limit and no feasible point of a grid over the box does better; constraints no point can meet, and
// targets the model cannot reach within them, are InputErrors naming the field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "../common/case_toml.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/calibration/optimize.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/case.hpp"
#include "sift/io/goal.hpp"
#include "sift/process_models/partition.hpp"
#include "synthetic.hpp"

namespace cal = sift::calibration;
namespace core = sift::core;
namespace fs = std::filesystem;

namespace {

const std::string kCase = R"([deck]
name = "square"
aperture_x_mm = 3.5   # the base
aperture_y_mm = 3.5
bar_x_mm = 3
bar_y_mm = 3
length_mm = 600
width_mm = 65
thickness_mm = 1
incline_deg = 15
)" + sift::test::kReferencePhysicsToml +
                          R"([feed]
rate_kg_s = 0.15
diameters_mm = [1, 1.5, 2, 2.5, 3, 3.25, 3.5, 4]
mass_fractions = [0.125, 0.125, 0.125, 0.125, 0.125, 0.125, 0.125, 0.125]
[run]
end_time_s = 1
segments = 5
)";

const std::string kHead = R"([goal]
fit = "fit.json"
case = "base.toml"
)";

class Optimize : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sift-optimize-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.toml") << kCase;
    const auto model = sift::process_models::find_model("shape-constant");
    const std::vector<double> truth = {1.6, 0.5, 120.0};
    const auto data = sift::testing::synthesize(model, truth, sift::testing::shape_series(), 2000, 1, 11);
    cal::FitOptions o;
    o.leave_one_out = false;
    const auto fit = cal::fit_model(model, data, o);
    std::ofstream(dir_ / "fit.json") << cal::fit_file_json(fit, data).dump(2);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static core::Goal goal(const std::string& body) {
    return core::parse_goal(kHead + body, "goal.toml", dir_.string());
  }
  static cal::CalibratedModel model() { return cal::load_calibrated_model((dir_ / "fit.json").string()); }

  static double d50_of(const cal::CalibratedModel& m, const core::ScreenDesign& d, const core::Feed& f) {
    const auto p = m.model.predict(d, f, m.theta, 5);
    return sift::process_models::summarize_partition(f.diameters(), p.partition_to_oversize()).d50;
  }

  /// Bars, open area and width of a design under the goal's rules.
  static void expect_rules(const core::Goal& g, const core::ScreenDesign& d) {
    EXPECT_GE(d.bar_x, g.min_bar * (1 - 1e-12));
    EXPECT_GE(d.bar_y, g.min_bar * (1 - 1e-12));
    EXPECT_NEAR(d.open_area(), g.open_area, 1e-9);
    const double n = d.width / d.pitch_x();
    EXPECT_NEAR(n, std::round(n), 1e-9);
    EXPECT_GE(std::round(n), 1.0);
    EXPECT_LE(std::abs(d.width - g.base.design.width),
              0.5 * d.pitch_x() + 1e-12);  // the nearest whole number
    EXPECT_GE(d.aperture_x, g.aperture_x.lo * (1 - 1e-12));
    EXPECT_LE(d.aperture_x, g.aperture_x.hi * (1 + 1e-12));
    EXPECT_GE(d.aperture_y, g.aperture_y.lo * (1 - 1e-12));
    EXPECT_LE(d.aperture_y, g.aperture_y.hi * (1 + 1e-12));
  }

  static fs::path dir_;
};
fs::path Optimize::dir_;

TEST_F(Optimize, D50TargetIsMetAtTheOptimumWithBothSidesFree) {
  const auto g = goal(R"(target = "d50"
d50_mm = 3.0
[constraints]
aperture_x_mm = [2.5, 6]
aperture_y_mm = [2.5, 14]
min_bar_mm = 2.2
)");
  const auto m = model();
  const auto r = cal::optimize_design(g, m);
  EXPECT_TRUE(r.two_sides);
  expect_rules(g, r.design);
  EXPECT_NEAR(d50_of(m, r.design, r.feed) * 1e3, 3.0, 0.01);
  EXPECT_NEAR(r.target.value * 1e3, 3.0, 1e-5);
  ASSERT_TRUE(r.bands.has_bands);
  EXPECT_LT(r.target.low, r.target.value);
  EXPECT_GT(r.target.high, r.target.value);
  EXPECT_GT(r.evaluations, 0);
  EXPECT_LT(r.wall_s, 5.0);

  // The case file written for it loads, and predicts the same d50.
  const std::string text =
      core::case_text_with_design(g.base.source_text, r.design, std::nullopt, "test\nline two");
  EXPECT_EQ(text.rfind("# test\n# line two\n", 0), 0u);
  EXPECT_NE(text.find("aperture_x_mm = "), std::string::npos);
  EXPECT_NE(text.find("# sift optimize (was 3.5)"), std::string::npos);
  const auto back = core::parse_case(text, "written");
  EXPECT_EQ(back.design.name, "square-optimized");
  EXPECT_NEAR(d50_of(m, back.design, back.feed) * 1e3, 3.0, 0.01);
  EXPECT_NEAR(back.design.open_area(), g.open_area, 1e-9);
}

TEST_F(Optimize, D50TargetWithOneSideKeptAsThePaperDoes) {
  const auto g = goal(R"(target = "d50"
d50_mm = 2.8
[constraints]
keep_aperture = "x"
aperture_y_mm = [2, 14]
bar_rule = "kept-side"
min_bar_mm = 1
feed_rate = "per-width"
)");
  const auto m = model();
  const auto r = cal::optimize_design(g, m);
  EXPECT_FALSE(r.two_sides);
  expect_rules(g, r.design);
  EXPECT_DOUBLE_EQ(r.design.aperture_x, 3.5e-3);
  EXPECT_DOUBLE_EQ(r.design.bar_x, 3e-3);  // the kept side keeps the case's bar
  EXPECT_NEAR(d50_of(m, r.design, r.feed) * 1e3, 2.8, 0.01);
  EXPECT_NEAR(r.feed.mass_rate_kg_s, 0.15 * r.design.width / 0.065, 1e-12);
  // The paper's rule: the bar along the flow is what core::bar_for_open_area gives.
  EXPECT_NEAR(r.design.bar_y, core::bar_for_open_area(r.design.aperture_y, 6.5e-3, 3.5e-3, g.open_area),
              1e-15);
}

TEST_F(Optimize, D50TargetAtAGivenOpenArea) {
  const auto g = goal(R"(target = "d50"
d50_mm = 2.6
[constraints]
aperture_x_mm = [2.5, 8]
aperture_y_mm = [3, 8]
open_area = 0.4
min_bar_mm = 1.5
)");
  const auto m = model();
  const auto r = cal::optimize_design(g, m);
  expect_rules(g, r.design);
  EXPECT_NEAR(r.design.open_area(), 0.4, 1e-9);
  EXPECT_NEAR(d50_of(m, r.design, r.feed) * 1e3, 2.6, 0.01);
}

TEST_F(Optimize, RecoveryGoalKeepsTheMisplacedLimitAndNothingFeasibleDoesBetter) {
  const auto g = goal(R"(target = "recovery"
cut_mm = 3
near_size_mm = 3.25
max_misplaced_percent = 8
[constraints]
aperture_x_mm = [2.5, 6]
aperture_y_mm = [2.5, 10]
min_bar_mm = 1
)");
  const auto m = model();
  const auto r = cal::optimize_design(g, m);
  expect_rules(g, r.design);
  const auto p = m.model.predict(r.design, r.feed, m.theta, 5);
  const double misplaced = p.classes[g.near_class].fraction_passing;
  EXPECT_LE(misplaced, 0.08 + 1e-12);
  EXPECT_GE(misplaced, 0.08 - 1e-6);  // the limit is what stops the aperture growing
  EXPECT_NEAR(r.misplaced.value, misplaced, 1e-12);
  const double recovery = cal::undersize_recovery(p, r.feed, g.undersize_classes);
  EXPECT_NEAR(r.target.value, recovery, 1e-12);
  EXPECT_LE(r.target.low, r.target.value);
  EXPECT_GE(r.target.high, r.target.value);
  // No feasible point of a 41 x 41 grid over the box does better.
  const auto box = core::feasible_box(g);
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) {
      const double ax = box.x.lo + (box.x.hi - box.x.lo) * i / 40,
                   ay = box.y.lo + (box.y.hi - box.y.lo) * j / 40;
      const auto d = core::goal_design(g, ax, ay);
      const auto q = m.model.predict(d, r.feed, m.theta, 5);
      if (q.classes[g.near_class].fraction_passing > 0.08) continue;
      EXPECT_LE(cal::undersize_recovery(q, r.feed, g.undersize_classes), recovery + 1e-6) << ax << " " << ay;
    }
}

/// The field an InputError names, or "" when `f` does not throw one.
template <class F>
std::string error_field(F&& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.field();
  }
  return "";
}

TEST_F(Optimize, InfeasibleConstraintsAndTargetsOutOfReachAreInputErrors) {
  const std::string box = "aperture_x_mm = [2.5, 6]\naperture_y_mm = [2.5, 14]\n";
  // Bars of 0.118 a at open area 0.8 cannot reach 2 mm below 6 mm.
  EXPECT_EQ(
      error_field([&] {
        goal("target = \"d50\"\nd50_mm = 3\n[constraints]\n" + box + "open_area = 0.8\nmin_bar_mm = 2\n");
      }),
      "constraints.min_bar_mm");
  // The kept side's pitch leaves at most 3.5 / 6.5 open.
  EXPECT_EQ(
      error_field([&] {
        goal(
            "target = \"d50\"\nd50_mm = 3\n[constraints]\nkeep_aperture = \"x\"\naperture_y_mm = [2, 14]\n"
            "bar_rule = \"kept-side\"\nopen_area = 0.6\n");
      }),
      "constraints.open_area");
  // The kept side's own bar is under the minimum.
  EXPECT_EQ(
      error_field([&] {
        goal(
            "target = \"d50\"\nd50_mm = 3\n[constraints]\nkeep_aperture = \"x\"\naperture_y_mm = [2, 14]\n"
            "bar_rule = \"kept-side\"\nmin_bar_mm = 3.5\n");
      }),
      "constraints.min_bar_mm");
  EXPECT_EQ(error_field([&] {
              goal(
                  "target = \"d50\"\nd50_mm = 3\n[constraints]\naperture_x_mm = [6, 2.5]\naperture_y_mm = "
                  "[2, 3]\n");
            }),
            "constraints.aperture_x_mm");
  EXPECT_EQ(error_field([&] { goal("target = \"d50\"\nd50_mm = 3\n[constraints]\n" + box + "shape = 1\n"); }),
            "constraints.shape");
  EXPECT_EQ(error_field([&] { goal("target = \"d50\"\nd50_mm = 4.5\n[constraints]\n" + box); }),
            "goal.d50_mm");
  EXPECT_EQ(error_field([&] {
              goal(
                  "target = \"recovery\"\ncut_mm = 3\nnear_size_mm = 3.3\nmax_misplaced_percent = "
                  "5\n[constraints]\n" +
                  box);
            }),
            "goal.near_size_mm");
  // Within the box the model's d50 stays below 2.6 mm, and the 3.25 mm class passes at least some %.
  const auto m = model();
  EXPECT_EQ(error_field([&] {
              cal::optimize_design(goal("target = \"d50\"\nd50_mm = 3.4\n[constraints]\naperture_x_mm = "
                                        "[2.5, 3.2]\naperture_y_mm = [2.5, 3.2]\n"),
                                   m);
            }),
            "goal.d50_mm");
  EXPECT_EQ(error_field([&] {
              cal::optimize_design(
                  goal("target = \"recovery\"\ncut_mm = 3\nnear_size_mm = 3.25\nmax_misplaced_percent = 0.1\n"
                       "[constraints]\naperture_x_mm = [4, 5]\naperture_y_mm = [4, 5]\n"),
                  m);
            }),
            "goal.max_misplaced_percent");
}

}  // namespace
