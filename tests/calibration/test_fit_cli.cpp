// `sift fit` and `sift predict` as a user runs them: JSON keys, fit.json round trip, sweeps, exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../common/case_toml.hpp"
#include "synthetic.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct CliRun {
  int status;
  std::string out, err;
};

class FitCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sift_fit_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // Lab-style CSV from the shape-constant law with binomial noise: 7 designs x 8 classes.
    const auto model = sift::process_models::find_model("shape-constant");
    const auto data =
        sift::testing::synthesize(model, {1.4, 0.6, 140.0}, sift::testing::shape_series(), 2000, 10, 3);
    std::ofstream csv(dir_ / "lab.csv");
    csv << "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,passed\n";
    csv.precision(12);
    for (const auto& d : data) {
      for (const auto& c : d.observed.classes) {
        csv << d.name << "," << d.design.aperture_x * 1e3 << "," << d.design.aperture_y * 1e3 << ","
            << d.design.bar_x * 1e3 << "," << d.design.bar_y * 1e3 << "," << d.design.length * 1e3 << ","
            << c.diameter * 1e3 << ",," << c.fed_count << "," << c.passed_count << "\n";
      }
    }
    std::ofstream toml(dir_ / "design.toml");
    toml << R"([deck]
name = "slot"
aperture_x_mm = 3.5
aperture_y_mm = 7.0
bar_x_mm = 3.0
bar_y_mm = 6.0
length_mm = 600
width_mm = 65
thickness_mm = 1.0
incline_deg = 15
)" + sift::test::kReferencePhysicsToml +
                R"([feed]
rate_kg_s = 0.1
diameters_mm = [1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 3.5, 4.0]
mass_fractions = [0.125, 0.125, 0.125, 0.125, 0.125, 0.125, 0.125, 0.125]
[run]
end_time_s = 1.0
segments = 6
)";
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static CliRun run_sift(const std::string& args) {
    const auto out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string("\"") + SIFT_BINARY + "\" " + args + " > \"" + out.string() +
                            "\" 2> \"" + err.string() + "\"";
    const int raw = std::system(cmd.c_str());
    auto slurp = [](const fs::path& p) {
      std::ifstream in(p);
      std::stringstream ss;
      ss << in.rdbuf();
      return ss.str();
    };
    return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
  }
  static std::string path(const std::string& name) { return "\"" + (dir_ / name).string() + "\""; }

  static fs::path dir_;
};
fs::path FitCli::dir_;

}  // namespace

TEST_F(FitCli, ListModels) {
  const auto r = run_sift("fit --list-models --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = json::parse(r.out);
  ASSERT_TRUE(j["models"].is_array());
  bool found = false;
  for (const auto& m : j["models"]) {
    EXPECT_TRUE(m.contains("name") && m.contains("description") && m["parameters"].is_array());
    for (const auto& p : m["parameters"])
      for (const char* k : {"name", "unit", "lower", "upper", "default"}) EXPECT_TRUE(p.contains(k)) << k;
    found = found || m["name"] == "shape-depth";
  }
  EXPECT_TRUE(found);
}

TEST_F(FitCli, FitThenPredict) {
  const auto r = run_sift("fit " + path("lab.csv") + " --model shape-constant --json -o " + path("fit.json"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["model"], "shape-constant");
  for (const char* k : {"r2", "rmse", "aic", "n_points", "leave_one_out", "parameters"})
    EXPECT_TRUE(j.contains(k)) << k;
  ASSERT_TRUE(j["parameters"].contains("shape_sensitivity"));
  for (const char* k : {"value", "std_error", "ci_low", "ci_high", "unit"})
    EXPECT_TRUE(j["parameters"]["shape_sensitivity"].contains(k)) << k;
  // The truth (0.6) inside a generous interval: this seed's draw is within its 95 % interval, and the
  // assertion is about the wiring, the coverage itself is tested in test_fit_recovery.
  const auto& s = j["parameters"]["shape_sensitivity"];
  EXPECT_LT(s["ci_low"].get<double>(), 0.6);
  EXPECT_GT(s["ci_high"].get<double>(), 0.6);
  ASSERT_EQ(j["leave_one_out"].size(), 7u);
  EXPECT_TRUE(j["leave_one_out"][0].contains("rmse_percentage_points"));
  EXPECT_EQ(j["leave_one_out"][0]["per_class"].size(), 8u);

  std::ifstream in(fs::path(dir_ / "fit.json"));
  const auto file = json::parse(in);
  EXPECT_EQ(file["sift_version"], SIFT_VERSION);
  EXPECT_EQ(file["data"].size(), 7u);

  const auto p = run_sift("predict " + path("fit.json") + " " + path("design.toml") + " --json");
  ASSERT_EQ(p.status, 0) << p.err;
  const auto pj = json::parse(p.out);
  ASSERT_EQ(pj["classes"].size(), 8u);
  for (const char* k : {"diameter_mm", "percent_passing", "along_deck_fraction"})
    EXPECT_TRUE(pj["classes"][0].contains(k)) << k;
  EXPECT_EQ(pj["classes"][0]["along_deck_fraction"].size(), 6u);  // run.segments of the case
  for (const char* k : {"d50_mm", "ep_mm", "imperfection"}) EXPECT_TRUE(pj[k].is_number()) << k;
  // The slot passes 2 mm particles at the fitted law, and nothing of 3.5 mm.
  EXPECT_GT(pj["classes"][2]["percent_passing"].get<double>(), 50.0);
  EXPECT_EQ(pj["classes"][6]["percent_passing"].get<double>(), 0.0);
}

// Issue 23: a fit of seven designs carries a model discrepancy, and `sift predict` adds the total band
// (new keys; the parameter band's keys unchanged) in JSON and text; the same fit without the key (as a
// fit file written before it) has no total band and says so.
TEST_F(FitCli, PredictTotalBandAndOldFitsWithout) {
  ASSERT_EQ(run_sift("fit " + path("lab.csv") + " --model shape-constant -o " + path("fit_d.json")).status,
            0);
  json fit;
  {
    std::ifstream in(fs::path(dir_ / "fit_d.json"));
    fit = json::parse(in);
  }
  ASSERT_TRUE(fit["discrepancy"].is_object()) << fit["discrepancy"].dump();
  EXPECT_EQ(fit["discrepancy"]["passing"]["scale"], "cloglog");
  const auto p = run_sift("predict " + path("fit_d.json") + " " + path("design.toml") + " --json");
  ASSERT_EQ(p.status, 0) << p.err;
  const auto pj = json::parse(p.out);
  EXPECT_TRUE(pj["total_band"].get<bool>());
  ASSERT_TRUE(pj["discrepancy"].is_object());
  for (const char* k : {"distance_spans", "passing_sigma_cloglog", "d50_sigma_ln", "ep_sigma_ln", "t"})
    EXPECT_TRUE(pj["discrepancy"].contains(k)) << k;
  for (const char* k : {"d50_mm_ci_low", "d50_mm_total_low", "d50_mm_total_high", "ep_mm_total_low"})
    EXPECT_TRUE(pj.contains(k)) << k;
  for (const auto& c : pj["classes"]) {
    ASSERT_TRUE(c.contains("percent_passing_ci_low") && c.contains("percent_passing_total_low")) << c.dump();
    // The total band contains the parameter band (it adds a variance).
    EXPECT_LE(c["percent_passing_total_low"].get<double>(), c["percent_passing_ci_low"].get<double>() + 1e-9);
    EXPECT_GE(c["percent_passing_total_high"].get<double>(),
              c["percent_passing_ci_high"].get<double>() - 1e-9);
  }
  const auto t = run_sift("predict " + path("fit_d.json") + " " + path("design.toml"));
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("95% total band"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("95% total bands (parameter + model discrepancy"), std::string::npos) << t.out;

  fit.erase("discrepancy");
  std::ofstream(dir_ / "fit_old.json") << fit.dump();
  const auto o = run_sift("predict " + path("fit_old.json") + " " + path("design.toml") + " --json");
  ASSERT_EQ(o.status, 0) << o.err;
  const auto oj = json::parse(o.out);
  EXPECT_FALSE(oj["total_band"].get<bool>());
  EXPECT_TRUE(oj["discrepancy"].is_null());
  EXPECT_FALSE(oj["classes"][0].contains("percent_passing_total_low"));
  const auto ot = run_sift("predict " + path("fit_old.json") + " " + path("design.toml"));
  EXPECT_NE(ot.out.find("no total band"), std::string::npos) << ot.out;
}

// The model's attempt statistics, under the names `sift attempts --json` gives the DEM's: the rate and p
// per attempt for a model with an attempt rate, and each kind apart for shape-conveyed, whose kinds add up.
TEST_F(FitCli, PredictGivesTheModelsAttemptsAsTheDemNamesThem) {
  auto r = run_sift("predict --model exponent-constant --param exponent=1.5 --param attempts_per_m=40 " +
                    path("design.toml") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = json::parse(r.out);
  EXPECT_NEAR(j["classes"][0]["attempts_per_m"].get<double>(), 40.0, 1e-9);  // the constant rate
  EXPECT_FALSE(j["classes"][0].contains("p_landing"));  // this model does not tell the kinds apart
  r = run_sift("predict --model shape-conveyed " + path("design.toml") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  j = json::parse(r.out);
  for (const auto& c : j["classes"]) {
    if (c["p_per_attempt"].is_null()) continue;  // a class that never attempts
    const double landings = c["landings_per_m"].get<double>(), crossings = c["crossings_per_m"].get<double>();
    EXPECT_NEAR(c["attempts_per_m"].get<double>(), landings + crossings, 1e-9 * (landings + crossings));
    const double mixed =
        (landings * c["p_landing"].get<double>() + crossings * c["p_crossing"].get<double>()) /
        (landings + crossings);
    EXPECT_NEAR(c["p_per_attempt"].get<double>(), mixed, 1e-12);
  }
  // p per attempt falls with size (the shape law), and is 0 beyond the aperture.
  EXPECT_GT(j["classes"][0]["p_per_attempt"].get<double>(), j["classes"][4]["p_per_attempt"].get<double>());
  EXPECT_EQ(j["classes"][7]["p_per_attempt"].get<double>(), 0.0);
}

TEST_F(FitCli, PredictSweep) {
  const auto r = run_sift("predict --model exponent-constant --param exponent=1.5 " + path("design.toml") +
                          " --vary aperture_y_mm=3.5:10:5 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = json::parse(r.out);
  ASSERT_EQ(j["sweep"].size(), 5u);
  EXPECT_DOUBLE_EQ(j["sweep"][0]["value"].get<double>(), 3.5);
  EXPECT_DOUBLE_EQ(j["sweep"][4]["value"].get<double>(), 10.0);
  EXPECT_EQ(j["parameters"]["exponent"], 1.5);
  // A longer slot (same bars) passes more of the 3 mm class.
  EXPECT_GT(j["sweep"][4]["classes"][4]["percent_passing"].get<double>(),
            j["sweep"][0]["classes"][4]["percent_passing"].get<double>());
  EXPECT_TRUE(j["sweep"][0].contains("d50_mm"));
}

// The feed rate is swept as the design keys are, and a sweep's design equals the case at that rate: the
// operating model's bed depth follows the rate per width, so a heavier feed changes its passings.
TEST_F(FitCli, PredictSweepsTheFeedRate) {
  std::string text;
  {
    std::ifstream in(dir_ / "design.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const auto at = text.find("rate_kg_s = 0.1");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "rate_kg_s = 0.4");
  std::ofstream(dir_ / "design_heavy.toml") << text;
  const std::string model = "predict --model shape-conveyed ";
  auto r = run_sift(model + path("design.toml") + " --vary rate_kg_s=0.1:0.4:2 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto sweep = json::parse(r.out);
  EXPECT_EQ(sweep["key"], "rate_kg_s");
  ASSERT_EQ(sweep["sweep"].size(), 2u);
  r = run_sift(model + path("design.toml") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto light = json::parse(r.out);
  r = run_sift(model + path("design_heavy.toml") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto heavy = json::parse(r.out);
  double change = 0;
  for (std::size_t k = 0; k < light["classes"].size(); ++k) {
    const double p0 = sweep["sweep"][0]["classes"][k]["percent_passing"].get<double>();
    const double p1 = sweep["sweep"][1]["classes"][k]["percent_passing"].get<double>();
    EXPECT_DOUBLE_EQ(p0, light["classes"][k]["percent_passing"].get<double>()) << k;
    EXPECT_DOUBLE_EQ(p1, heavy["classes"][k]["percent_passing"].get<double>()) << k;
    change = std::max(change, std::abs(p1 - p0));
  }
  EXPECT_GT(change, 1.0);  // percentage points: four times the load is no small change
  r = run_sift(model + path("design.toml") + " --vary rate_kg_s=0.1:2000:2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("rate_kg_s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[0, 1000]"), std::string::npos) << r.err;
}

TEST_F(FitCli, BadInputExitsTwoAndNamesTheField) {
  auto r =
      run_sift("predict --model exponent-constant " + path("design.toml") + " --vary aperture_z_mm=1:2:3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("aperture_z_mm"), std::string::npos) << r.err;
  r = run_sift("predict --model exponent-constant " + path("design.toml") + " --vary aperture_x_mm=-1:2:3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("aperture_x_mm"), std::string::npos) << r.err;
  r = run_sift("predict --model exponent-constant --param exponent=99 " + path("design.toml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("exponent"), std::string::npos) << r.err;
  r = run_sift("fit " + path("lab.csv") + " --model no-such-model");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--model"), std::string::npos) << r.err;
  {
    std::ofstream bad(dir_ / "bad.csv");
    bad << "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,passed\n"
        << "sq,3.5,3.5,3,3,600,2.0,,100,50\n"
        << "sq,3.5,3.5,3,3,600,two,,100,50\n";
  }
  r = run_sift("fit " + path("bad.csv") + " --model exponent-constant -o " + path("never.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.csv:3:diameter_mm (column 7)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "never.json"));
}
