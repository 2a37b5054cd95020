// End to end: `sift optimize` on the tiny screen, with a geometric-constant fit made by `sift fit` from a
// `sift predict --csv` of that screen. Checks that it writes a case that core::load_case reads and that
// predicts the target, that --json has its keys, that bad goal files exit with status 2 naming the field,
// and that --verify runs the DEM of the design and compares it with the prediction.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sift/io/case.hpp"
#include "sift_dir.hpp"
#include "tiny_case.hpp"

namespace fs = std::filesystem;

namespace {

using sift::testing::kTinyCase;

const char* kGoal = R"([goal]
fit = "fit.json"
case = "tiny.toml"
target = "d50"
d50_mm = 2.5

[constraints]
aperture_x_mm = [2.5, 6]
aperture_y_mm = [2.5, 6]
min_bar_mm = 0.5
)";

class OptimizeCli : public sift::testing::SiftDir {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sift-optimize-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tiny.toml") << kTinyCase;
    std::ofstream(dir_ / "goal.toml") << kGoal;
    ASSERT_EQ(sift("predict --model geometric-constant --param attempts_per_m=300 tiny.toml --csv data.csv"),
              0)
        << text("err.txt");
    ASSERT_EQ(sift("fit data.csv --model geometric-constant -o fit.json"), 0) << text("err.txt");
  }
  void TearDown() override { fs::remove_all(dir_); }
};

TEST_F(OptimizeCli, WritesALoadableCaseAndJsonWithItsKeys) {
  ASSERT_EQ(sift("optimize goal.toml -o design.toml --json"), 0) << text("err.txt");
  const auto j = json("out.txt");
  for (const char* k : {"goal", "fit", "case", "model", "target", "design", "design_file", "classes",
                        "intervals", "d50_mm", "d50_mm_ci_low", "d50_mm_ci_high", "ep_mm", "algorithm",
                        "evaluations", "wall_s", "total_wall_s", "verify"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["model"], "geometric-constant");
  EXPECT_TRUE(j["verify"].is_null());
  const auto& t = j["target"];
  EXPECT_EQ(t["kind"], "d50");
  for (const char* k : {"goal_mm", "predicted_mm", "ci_low_mm", "ci_high_mm"})
    EXPECT_TRUE(t.contains(k)) << k;
  EXPECT_NEAR(t["predicted_mm"].get<double>(), 2.5, 0.01);
  EXPECT_LE(t["ci_low_mm"].get<double>(), t["predicted_mm"].get<double>() + 1e-9);
  EXPECT_GE(t["ci_high_mm"].get<double>(), t["predicted_mm"].get<double>() - 1e-9);
  const auto& d = j["design"];
  for (const char* k : {"aperture_x_mm", "aperture_y_mm", "bar_x_mm", "bar_y_mm", "width_mm",
                        "pitches_across", "open_area", "shape_ratio", "feed_rate_kg_s", "bar_rule"})
    EXPECT_TRUE(d.contains(k)) << k;
  ASSERT_EQ(j["classes"].size(), 3u);
  for (const auto& c : j["classes"])
    for (const char* k :
         {"diameter_mm", "percent_passing", "percent_passing_ci_low", "percent_passing_ci_high"})
      EXPECT_TRUE(c.contains(k)) << k;
  EXPECT_GT(j["evaluations"].get<int>(), 0);
  EXPECT_LT(j["total_wall_s"].get<double>(), 5.0);  // the speed promised for an optimize without --verify

  // The design file: the tiny case with its [deck] geometry replaced, and a comment saying so.
  const std::string written = text("design.toml");
  EXPECT_EQ(written.rfind("# Written by sift optimize from the goal goal.toml", 0), 0u) << written;
  const auto c = sift::core::load_case((dir_ / "design.toml").string());
  EXPECT_NEAR(c.design.aperture_x * 1e3, d["aperture_x_mm"].get<double>(), 1e-9);
  EXPECT_NEAR(c.design.aperture_y * 1e3, d["aperture_y_mm"].get<double>(), 1e-9);
  EXPECT_NEAR(c.design.bar_x * 1e3, d["bar_x_mm"].get<double>(), 1e-9);
  EXPECT_NEAR(c.design.width * 1e3, d["width_mm"].get<double>(), 1e-9);
  EXPECT_GE(c.design.bar_x, 0.5e-3 - 1e-12);
  EXPECT_GE(c.design.bar_y, 0.5e-3 - 1e-12);
  const double n = c.design.width / c.design.pitch_x();
  EXPECT_NEAR(n, std::round(n), 1e-9);
  EXPECT_EQ(c.design.name, "tiny-optimized");
  EXPECT_EQ(c.feed.classes.size(), 3u);
  EXPECT_DOUBLE_EQ(c.design.length, 0.052);
  // `sift predict` of the written case gives the target.
  ASSERT_EQ(sift("predict fit.json design.toml --json"), 0) << text("err.txt");
  EXPECT_NEAR(json("out.txt")["d50_mm"].get<double>(), 2.5, 0.01);

  // The table, and the default output name (GOAL-design.toml in the current folder).
  ASSERT_EQ(sift("optimize goal.toml"), 0) << text("err.txt");
  EXPECT_NE(text("out.txt").find("predicted: d50 2.5000 mm"), std::string::npos) << text("out.txt");
  EXPECT_TRUE(fs::exists(dir_ / "goal-design.toml"));
}

TEST_F(OptimizeCli, RecoveryGoalKeepsTheMisplacedLimit) {
  std::ofstream(dir_ / "rec.toml") << R"([goal]
fit = "fit.json"
case = "tiny.toml"
target = "recovery"
cut_mm = 3
near_size_mm = 3
max_misplaced_percent = 20
[constraints]
keep_aperture = "y"
aperture_x_mm = [2.5, 6]
bar_rule = "kept-side"
)";
  ASSERT_EQ(sift("optimize rec.toml -o rec-design.toml --json"), 0) << text("err.txt");
  const auto t = json("out.txt")["target"];
  EXPECT_EQ(t["kind"], "recovery");
  EXPECT_LE(t["misplaced_percent"].get<double>(), 20 + 1e-9);
  EXPECT_GT(t["predicted_percent"].get<double>(), 0);
  EXPECT_NO_THROW(sift::core::load_case((dir_ / "rec-design.toml").string()));
}

// Issue 23: the optimum says where it lies against the fit's domain, and gives the total band (parameter +
// model discrepancy) where the fit has one. One design (the fixture's fit) has no discrepancy; four designs
// of slots 3.5 to 7 mm along the flow, drawn from the shape law and fitted by the exponent law (which
// cannot follow it), have one, and a square optimum at a_x = 5.7 mm lies outside their a_x = 3.5 mm.
TEST_F(OptimizeCli, SaysWhereTheOptimumLiesAndGivesTheTotalBand) {
  ASSERT_EQ(sift("optimize goal.toml -o design.toml --json"), 0) << text("err.txt");
  auto j = json("out.txt");
  ASSERT_TRUE(j.contains("domain"));
  ASSERT_TRUE(j["domain"].is_object()) << j["domain"].dump();
  EXPECT_EQ(j["outside_domain"].get<bool>(), j["domain"]["status"] != "inside");
  EXPECT_FALSE(j["total_band"].get<bool>());  // one design: no leave-one-design-out, no discrepancy
  EXPECT_FALSE(j["classes"][0].contains("percent_passing_total_low"));

  ASSERT_EQ(sift("predict --model shape-constant --param exponent=1.5 --param shape_sensitivity=0.8 "
                 "tiny.toml --vary aperture_y_mm=3.5:7:4 --csv d4.csv"),
            0)
      << text("err.txt");
  ASSERT_EQ(sift("fit d4.csv --model exponent-constant -o fit4.json"), 0) << text("err.txt");
  std::string goal = kGoal;
  goal.replace(goal.find("fit.json"), 8, "fit4.json");
  goal.replace(goal.find("d50_mm = 2.5"), 12, "d50_mm = 2.3");
  std::ofstream(dir_ / "goal4.toml") << goal;
  ASSERT_EQ(sift("optimize goal4.toml -o design4.toml --json"), 0) << text("err.txt");
  j = json("out.txt");
  EXPECT_TRUE(j["total_band"].get<bool>());
  EXPECT_TRUE(j["outside_domain"].get<bool>()) << j["domain"].dump();
  EXPECT_NE(j["domain"]["status"], "inside");
  int banded = 0;
  for (const auto& c : j["classes"]) {
    ASSERT_TRUE(c.contains("percent_passing_total_low")) << c.dump();
    if (!c["percent_passing_total_low"].is_number() || !c["percent_passing_ci_low"].is_number()) continue;
    // The total band adds the discrepancy's variance to the parameter band's: it contains it.
    EXPECT_LE(c["percent_passing_total_low"].get<double>(), c["percent_passing_ci_low"].get<double>() + 1e-9);
    EXPECT_GE(c["percent_passing_total_high"].get<double>(),
              c["percent_passing_ci_high"].get<double>() - 1e-9);
    banded += c["percent_passing_total_high"].get<double>() > c["percent_passing_total_low"].get<double>();
  }
  EXPECT_GT(banded, 0);
  ASSERT_EQ(sift("optimize goal4.toml -o design4.toml"), 0) << text("err.txt");
  EXPECT_NE(text("out.txt").find("WARNING: the optimum lies outside the fit's domain"), std::string::npos)
      << text("out.txt");
  EXPECT_NE(text("out.txt").find("95 % total band"), std::string::npos) << text("out.txt");
}

TEST_F(OptimizeCli, BadGoalFilesExitWithStatus2NamingTheField) {
  const std::string head = "[goal]\nfit = \"fit.json\"\ncase = \"tiny.toml\"\n";
  const std::string box = "[constraints]\naperture_x_mm = [2.5, 6]\naperture_y_mm = [2.5, 6]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + "target = \"d50\"\nd50_mm = 2.5\ncolour = 1\n" + box, "goal.colour"},
      {head + "target = \"cut\"\n" + box, "goal.target"},
      {head + "target = \"d50\"\nd50_mm = 4.5\n" + box, "goal.d50_mm"},
      {head + "target = \"d50\"\nd50_mm = 2.5\nnear_size_mm = 3\n" + box, "goal.near_size_mm"},
      {head + "target = \"recovery\"\ncut_mm = 3\nnear_size_mm = 3.5\nmax_misplaced_percent = 5\n" + box,
       "goal.near_size_mm"},
      {head + "target = \"recovery\"\ncut_mm = 3\nnear_size_mm = 3\nmax_misplaced_percent = 100\n" + box,
       "goal.max_misplaced_percent"},
      {"[goal]\nfit = \"nofit.json\"\ncase = \"tiny.toml\"\ntarget = \"d50\"\nd50_mm = 2.5\n" + box,
       "goal.fit"},
      {"[goal]\nfit = \"fit.json\"\ncase = \"nocase.toml\"\ntarget = \"d50\"\nd50_mm = 2.5\n" + box,
       "goal.case"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n[constraints]\naperture_x_mm = [6, 2.5]\naperture_y_mm = "
              "[2.5, 6]\n",
       "constraints.aperture_x_mm"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n[constraints]\naperture_x_mm = [2.5, 6, 7]\naperture_y_mm = "
              "[2.5, 6]\n",
       "constraints.aperture_x_mm"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n[constraints]\naperture_x_mm = [2.5, 6]\n",
       "constraints.aperture_y_mm"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n" + box + "open_area = 1.5\n", "constraints.open_area"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n" + box + "open_area = \"base\"\n", "constraints.open_area"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n" + box + "open_area = 0.8\nmin_bar_mm = 2\n",
       "constraints.min_bar_mm"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n" + box + "keep_aperture = \"z\"\n",
       "constraints.keep_aperture"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n" + box + "bar_rule = \"kept-side\"\n",
       "constraints.bar_rule"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n" + box + "keep_aperture_mm = 3\n",
       "constraints.keep_aperture_mm"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n" + box + "feed_rate = \"double\"\n", "constraints.feed_rate"},
      {head + "target = \"d50\"\nd50_mm = 2.5\n" + box + "[design]\n", "design"},
      // The model cannot bring d50 to 3.4 mm with apertures of at most 3 mm.
      {head + "target = \"d50\"\nd50_mm = 3.4\n[constraints]\naperture_x_mm = [2.5, 3]\naperture_y_mm = "
              "[2.5, 3]\n",
       "goal.d50_mm"},
  };
  for (const auto& [goal, field] : cases) {
    std::ofstream(dir_ / "bad.toml") << goal;
    EXPECT_EQ(sift("optimize bad.toml -o bad-design.toml"), 2) << field << "\n" << text("err.txt");
    EXPECT_NE(text("err.txt").find(field), std::string::npos) << field << ": " << text("err.txt");
    EXPECT_FALSE(fs::exists(dir_ / "bad-design.toml")) << field;
  }
  EXPECT_EQ(sift("optimize goal.toml --verify --verify-end-time 0.05"), 2);  // not after steady_from_s = 0.1
  EXPECT_NE(text("err.txt").find("--verify-end-time"), std::string::npos) << text("err.txt");
}

TEST_F(OptimizeCli, VerifyRunsTheDemOfTheDesign) {
  // A shorter run of the same design first (as a killed --verify leaves one): the next --verify resumes
  // it from its last checkpoint and ends as a run made in one go.
  ASSERT_EQ(sift("optimize goal.toml -o design.toml --verify --verify-end-time 0.15 --threads 1"), 0)
      << text("err.txt");
  ASSERT_EQ(sift("optimize goal.toml -o design.toml --json --verify --verify-end-time 0.2 --threads 1"), 0)
      << text("err.txt");
  EXPECT_NE(text("err.txt").find("resuming"), std::string::npos) << text("err.txt");
  const auto resumed = json("out.txt");
  fs::remove(dir_ / "design.h5");
  ASSERT_EQ(sift("optimize goal.toml -o design.toml --json --verify --verify-end-time 0.2 --threads 1"), 0)
      << text("err.txt");
  EXPECT_EQ(text("err.txt").find("resuming"), std::string::npos) << text("err.txt");
  const auto j = json("out.txt");
  EXPECT_EQ(resumed["verify"]["classes"], j["verify"]["classes"]);
  {
    // Another target, another optimum: the run of the old design is kept aside, not resumed or lost.
    std::string other = kGoal;
    other.replace(other.find("d50_mm = 2.5"), 12, "d50_mm = 2.6");
    std::ofstream(dir_ / "goal2.toml") << other;
    ASSERT_EQ(sift("optimize goal2.toml -o design.toml --verify --verify-end-time 0.15 --threads 1"), 0)
        << text("err.txt");
    EXPECT_TRUE(fs::exists(dir_ / "design.h5.previous")) << text("err.txt");
    EXPECT_EQ(text("err.txt").find("resuming"), std::string::npos) << text("err.txt");
  }
  ASSERT_TRUE(j["verify"].is_object());
  const auto& v = j["verify"];
  EXPECT_TRUE(fs::exists(dir_ / "design.h5"));
  // A run ends at the first whole step at or after its end time: within one automatic step of this case
  // (t_c/12.5 of its finest sphere, under 1e-5 s).
  EXPECT_NEAR(v["end_time_s"].get<double>(), 0.2, 1e-5);
  ASSERT_EQ(v["classes"].size(), 3u);
  for (const auto& c : v["classes"]) {
    for (const char* k :
         {"diameter_mm", "predicted_percent", "predicted_ci_low", "predicted_ci_high", "simulated_percent",
          "simulated_ci_low", "simulated_ci_high", "inside", "intervals_overlap"})
      EXPECT_TRUE(c.contains(k)) << k;
    EXPECT_GE(c["simulated_percent"].get<double>(), 0.0);
    EXPECT_LE(c["simulated_percent"].get<double>(), 100.0);
  }
  EXPECT_TRUE(v.contains("simulated_d50_mm"));
  EXPECT_TRUE(v.contains("target_inside"));
  EXPECT_EQ(v["class_count"].get<int>(), 3);
  // The table says the same.
  ASSERT_EQ(sift("optimize goal.toml -o design.toml --verify --verify-end-time 0.2 --threads 1"), 0)
      << text("err.txt");
  EXPECT_NE(text("out.txt").find("verify: "), std::string::npos) << text("out.txt");
}

}  // namespace
