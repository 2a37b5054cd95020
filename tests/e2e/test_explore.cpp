// End to end: `sift explore` on a tiny space (the tiny case of test_simulate, three candidate decks, two
// measured designs made by `sift predict --csv`, a budget of two short DEM runs). Checks that it runs two
// rounds and records them with the stop, that each round runs the candidate with the widest interval,
// that a second call redoes nothing, that a half-done run resumes (and a killed exploration continues)
// to the same numbers, that a grid gets its bars from the open area, and that bad space files exit with
// status 2 naming the field.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "sift_dir.hpp"
#include "tiny_case.hpp"

namespace fs = std::filesystem;

namespace {

using sift::testing::kTinyCase;

// The exponent law cannot follow the shape law that made the data (a square and a slot along the flow),
// so the fit has a residual scale and every candidate a band.
const char* kSpace = R"([explore]
model = "exponent-constant"
case = "tiny.toml"
data = ["d.csv"]
budget_runs = 2
target_width_pp = 0.01
end_time_s = 0.3
steady_from_s = 0.1

[candidates]
designs = [{aperture_x_mm = 3.5, aperture_y_mm = 5.25},
           {aperture_x_mm = 5.25, aperture_y_mm = 3.5},
           {aperture_x_mm = 3.5, aperture_y_mm = 10.5, bar_x_mm = 3, bar_y_mm = 9}]
)";

class Explore : public sift::testing::SiftDir {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sift-explore-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tiny.toml") << kTinyCase;
    std::ofstream(dir_ / "space.toml") << kSpace;
    ASSERT_EQ(
        sift("predict --model shape-constant --param exponent=1.5 --param shape_sensitivity=0.8 "
             "--param attempts_per_m=300 tiny.toml --vary aperture_y_mm=3.5:7:2 --csv d.csv --csv-fed 3000"),
        0)
        << text("err.txt");
  }
  void TearDown() override { fs::remove_all(dir_); }
};

double width_of(const nlohmann::json& c) {
  return c["widest_interval_pp"].is_number() ? c["widest_interval_pp"].get<double>() : INFINITY;
}

/// The rounds without what differs from session to session (wall times).
nlohmann::json without_wall(nlohmann::json rounds) {
  for (auto& r : rounds)
    if (r.contains("run")) r["run"].erase("wall_s");
  return rounds;
}

TEST_F(Explore, RunsTheWidestCandidateEachRoundAndResumes) {
  ASSERT_EQ(sift("explore space.toml -o whole --threads 1 --json"), 0) << text("err.txt");
  const auto doc = json("out.txt");
  EXPECT_EQ(doc, json("whole/rounds.json"));
  const auto& rounds = doc["rounds"];
  ASSERT_EQ(rounds.size(), 3u);  // two rounds that ran, and the one that stopped
  EXPECT_EQ(doc["runs"], 2);
  EXPECT_EQ(rounds[2]["stop"], "budget");
  EXPECT_TRUE(rounds[2]["chosen"].is_null());
  EXPECT_NE(doc["stop_reason"].get<std::string>().find("budget spent: 2 of 2"), std::string::npos);
  EXPECT_EQ(doc["final_fit"], rounds[2]["fit"]);
  std::set<std::string> chosen;
  for (int r = 0; r < 3; ++r) {
    const auto& round = rounds[r];
    EXPECT_EQ(round["round"], r + 1);
    EXPECT_EQ(round["data_designs"], 2 + r);  // the CSV's two designs, then one more per run
    ASSERT_TRUE(round["fit"].is_object()) << round.dump();
    ASSERT_EQ(round["fit"]["parameters"].size(), 2u);
    for (const auto& p : round["fit"]["parameters"]) {
      EXPECT_LE(p["ci_low"].get<double>(), p["value"].get<double>()) << p.dump();
      EXPECT_GE(p["ci_high"].get<double>(), p["value"].get<double>()) << p.dump();
    }
    ASSERT_EQ(round["candidates"].size(), 3u);
    double widest = -1, widest_free = -1;
    for (const auto& c : round["candidates"]) {
      widest = std::max(widest, width_of(c));
      if (!c["has_data"].get<bool>()) widest_free = std::max(widest_free, width_of(c));
    }
    EXPECT_DOUBLE_EQ(round["widest_interval_pp"].get<double>(), widest);
    EXPECT_GT(widest, 0.0);
    // The target is judged on the candidates without data only.
    if (widest_free >= 0)
      EXPECT_DOUBLE_EQ(round["widest_without_data_pp"].get<double>(), widest_free);
    else
      EXPECT_TRUE(round["widest_without_data_pp"].is_null());
    if (r == 2) break;
    // The run is a candidate without data whose interval is the widest (ties: below).
    const auto& c = round["chosen"];
    for (const auto& o : round["candidates"])
      if (o["name"] == c["name"]) {
        EXPECT_FALSE(o["has_data"].get<bool>());
        EXPECT_DOUBLE_EQ(width_of(o), widest_free) << round.dump(1);
      }
    EXPECT_DOUBLE_EQ(c["widest_interval_pp"].get<double>(), widest_free);
    EXPECT_TRUE(chosen.insert(c["name"].get<std::string>()).second);
    EXPECT_EQ(round["run"]["status"], "done");
    for (const char* key : {"case", "run", "log", "summary"})
      EXPECT_TRUE(fs::exists(dir_ / "whole" / c[key].get<std::string>())) << key;
    // The run's case is the template's with the candidate's deck and the space's run control.
    const auto summary = json("whole/" + c["summary"].get<std::string>());
    const std::string case_toml = summary["case_toml"];
    EXPECT_NE(case_toml.find("end_time_s = 0.3"), std::string::npos) << case_toml;
    EXPECT_NE(case_toml.find("aperture_y_mm = " + std::string(c["name"] == "c3"   ? "10.5"
                                                              : c["name"] == "c1" ? "5.25"
                                                                                  : "3.5")),
              std::string::npos)
        << case_toml;
    EXPECT_NEAR(summary["end_time_s"].get<double>(), 0.3, 1e-4);
    // The candidate run in this round has data in the next.
    for (const auto& next : rounds[r + 1]["candidates"])
      if (next["name"] == c["name"]) {
        EXPECT_TRUE(next["has_data"].get<bool>());
      }
  }
  // c3, the slot 3x longer than the square, is the farthest extrapolation: the first run. Then the
  // exponent law, symmetric in a_x and a_y, gives c1 (3.5 x 5.25) and c2 (5.25 x 3.5) the same band: the
  // tie goes to c2, the farther from the designs with data (ln 1.5 from the square against ln(7/5.25)).
  EXPECT_EQ(rounds[0]["chosen"]["name"], "c3");
  EXPECT_NEAR(width_of(rounds[1]["candidates"][0]), width_of(rounds[1]["candidates"][1]), 1e-9);
  EXPECT_EQ(rounds[1]["chosen"]["name"], "c2");

  // The same command again: nothing is run, nothing rewritten.
  const std::string before = text("whole/rounds.json");
  std::map<std::string, fs::file_time_type> stamps;
  for (const auto& e : fs::directory_iterator(dir_ / "whole/runs"))
    stamps[e.path().string()] = e.last_write_time();
  ASSERT_EQ(sift("explore space.toml -o whole --threads 1"), 0) << text("err.txt");
  const std::string log = text("err.txt");
  EXPECT_NE(log.find("finished before"), std::string::npos) << log;
  EXPECT_EQ(log.find("starting"), std::string::npos) << log;
  EXPECT_EQ(log.find("resuming"), std::string::npos) << log;
  EXPECT_EQ(text("whole/rounds.json"), before);
  for (const auto& [path, t] : stamps) EXPECT_EQ(fs::last_write_time(path), t) << path;
  EXPECT_NE(text("out.txt").find("stopped: budget spent"), std::string::npos) << text("out.txt");

  // A run cut short in round 2 (its run file published at 0.15 of 0.3 s, no summary, the stop not yet
  // decided): the next call resumes that run alone and ends where the uninterrupted one did.
  fs::copy(dir_ / "whole", dir_ / "half", fs::copy_options::recursive);
  const std::string second = rounds[1]["chosen"]["name"];
  const std::string stem = "r02-" + second;
  fs::remove(dir_ / "half/summaries" / (stem + ".json"));
  fs::remove(dir_ / "half/runs" / (stem + ".h5"));
  auto state = json("half/rounds.json");
  state["rounds"].erase(2);
  state["rounds"][1]["run"]["status"] = "running";
  std::ofstream(dir_ / "half/rounds.json") << state.dump(2);
  ASSERT_EQ(sift("simulate half/cases/" + stem + ".toml -o half/runs/" + stem +
                 ".h5 --end-time 0.15 --threads 1 --quiet"),
            0)
      << text("err.txt");
  ASSERT_EQ(sift("explore space.toml -o half --threads 1 --json"), 0) << text("err.txt");
  const std::string log2 = text("err.txt");
  EXPECT_NE(log2.find("resuming " + stem), std::string::npos) << log2;
  EXPECT_EQ(log2.find("starting"), std::string::npos) << log2;
  EXPECT_EQ(json("half/summaries/" + stem + ".json")["classes"],
            json("whole/summaries/" + stem + ".json")["classes"]);
  EXPECT_EQ(without_wall(json("half/rounds.json")["rounds"]), without_wall(rounds));

  // A larger budget continues the finished exploration: a third run, then no candidate is left.
  std::string bigger = kSpace;
  bigger.replace(bigger.find("budget_runs = 2"), 15, "budget_runs = 4");
  std::ofstream(dir_ / "space.toml") << bigger;
  ASSERT_EQ(sift("explore space.toml -o whole --threads 1 --json"), 0) << text("err.txt");
  const auto more = json("out.txt");
  ASSERT_EQ(more["rounds"].size(), 4u);
  EXPECT_EQ(more["runs"], 3);
  EXPECT_EQ(without_wall(nlohmann::json(
                std::vector<nlohmann::json>(more["rounds"].begin(), more["rounds"].begin() + 2))),
            without_wall(nlohmann::json(std::vector<nlohmann::json>(rounds.begin(), rounds.begin() + 2))));
  EXPECT_EQ(more["rounds"][3]["stop"], "exhausted");  // all three candidates have data now
}

TEST_F(Explore, KilledExplorationContinues) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    setpgid(0, 0);  // its own group, so that the kill reaches its run as a terminal's ^C would
    if (chdir(dir_.c_str()) != 0) _exit(127);
    setenv("OMP_WAIT_POLICY", "passive", 1);
    const int fd = open("/dev/null", O_WRONLY);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(SIFT_BINARY, SIFT_BINARY, "explore", "space.toml", "-o", "cut", "--threads", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(child, child);
  // Kill while the first run is half-written (published at a checkpoint, not finished).
  const fs::path h5 = dir_ / "cut/runs/r01-c3.h5";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!(fs::exists(h5) && fs::exists(h5.string() + ".partial")) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(-child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  const bool killed = WIFSIGNALED(status);
  if (killed) {
    const auto state = json("cut/rounds.json");  // written before the run started
    ASSERT_EQ(state["rounds"].size(), 1u);
    EXPECT_EQ(state["rounds"][0]["run"]["status"], "running");
  }
  ASSERT_EQ(sift("explore space.toml -o cut --threads 1"), 0) << text("err.txt");
  if (killed) {
    EXPECT_NE(text("err.txt").find("resuming r01-c3"), std::string::npos) << text("err.txt");
  }
  ASSERT_EQ(sift("explore space.toml -o whole --threads 1"), 0) << text("err.txt");
  EXPECT_EQ(without_wall(json("cut/rounds.json")["rounds"]),
            without_wall(json("whole/rounds.json")["rounds"]));
  if (!killed) GTEST_SKIP() << "the exploration finished before the kill";
}

TEST_F(Explore, GridBarsKeepTheOpenAreaAndBudgetZeroRunsNothing) {
  // A 3 x 3 grid at the case's open area, ranked once (no budget), stopping below `target` pp.
  auto grid = [](const std::string& target) {
    return R"([explore]
model = "exponent-constant"
case = "tiny.toml"
data = ["*.csv"]
budget_runs = 0
target_width_pp = )" +
           target + R"(
feed_rate = "per-width"
[candidates]
aperture_x_mm = [3.5, 7]
aperture_y_mm = [3.5, 10.5]
points = 3
open_area = "case"
)";
  };
  std::ofstream(dir_ / "grid.toml") << grid("0.01");
  ASSERT_EQ(sift("explore grid.toml -o g --json"), 0) << text("err.txt");
  const auto doc = json("out.txt");
  ASSERT_EQ(doc["rounds"].size(), 1u);
  EXPECT_EQ(doc["rounds"][0]["stop"], "budget");
  EXPECT_EQ(doc["runs"], 0);
  EXPECT_FALSE(fs::exists(dir_ / "g/runs/r01-c1.h5"));
  {
    // A target just above the widest interval among the candidates without data is met, whatever the
    // intervals of the designs with data (a design the DEM has answered is known from its run).
    const double open = doc["rounds"][0]["widest_without_data_pp"].get<double>();
    std::ofstream(dir_ / "grid2.toml") << grid(std::to_string(open * 1.001 + 1e-9));
    ASSERT_EQ(sift("explore grid2.toml -o g2 --json"), 0) << text("err.txt");
    const auto met = json("out.txt");
    EXPECT_EQ(met["rounds"][0]["stop"], "target") << met["rounds"][0].dump(1);
  }
  const auto& cands = doc["rounds"][0]["candidates"];
  ASSERT_EQ(cands.size(), 9u);
  const double oa = 3.5 * 3.5 / (6.5 * 6.5);
  for (const auto& c : cands) {
    const double ax = c["aperture_x_mm"], ay = c["aperture_y_mm"], bx = c["bar_x_mm"], by = c["bar_y_mm"];
    EXPECT_NEAR(bx / ax, 3.0 / 3.5, 1e-12);
    EXPECT_NEAR(by / ay, 3.0 / 3.5, 1e-12);
    EXPECT_NEAR(ax * ay / ((ax + bx) * (ay + by)), oa, 1e-12);
    const double pitches = c["width_mm"].get<double>() / (ax + bx);
    EXPECT_NEAR(pitches, std::round(pitches), 1e-6);
    EXPECT_NEAR(c["feed_rate_kg_s"].get<double>(), 0.004 * c["width_mm"].get<double>() / 13.0, 1e-15);
  }
  // a_x outer, a_y inner: c1 = 3.5 x 3.5 (the CSV's square: it has data), c2 = 3.5 x 7, c4 = 5.25 x 3.5.
  EXPECT_TRUE(cands[0]["has_data"].get<bool>());
  EXPECT_DOUBLE_EQ(cands[1]["aperture_y_mm"].get<double>(), 7.0);
  EXPECT_DOUBLE_EQ(cands[3]["aperture_x_mm"].get<double>(), 5.25);
  // Another space in the same folder is refused.
  ASSERT_EQ(sift("explore space.toml -o g"), 2);
  EXPECT_NE(text("err.txt").find("-o"), std::string::npos) << text("err.txt");
}

// Issue 23: with three or more designs the fit learns a model discrepancy, and the exploration ranks and
// stops on the total band (parameter + discrepancy): the round says so, every candidate's ranked width is
// at least its parameter band's, and a target between the two widths is not met on the parameter band.
TEST_F(Explore, RanksOnTheTotalBandWithThreeDesigns) {
  ASSERT_EQ(
      sift("predict --model shape-constant --param exponent=1.5 --param shape_sensitivity=0.8 "
           "--param attempts_per_m=300 tiny.toml --vary aperture_y_mm=3.5:7:4 --csv d4.csv --csv-fed 3000"),
      0)
      << text("err.txt");
  auto space = [](const std::string& data, const std::string& target) {
    return R"([explore]
model = "exponent-constant"
case = "tiny.toml"
data = [")" +
           data + R"("]
budget_runs = 0
target_width_pp = )" +
           target + R"(
[candidates]
designs = [{aperture_x_mm = 3.5, aperture_y_mm = 5.25},
           {aperture_x_mm = 5.25, aperture_y_mm = 3.5},
           {aperture_x_mm = 3.5, aperture_y_mm = 10.5, bar_x_mm = 3, bar_y_mm = 9}]
)";
  };
  std::ofstream(dir_ / "two.toml") << space("d.csv", "0.01");
  ASSERT_EQ(sift("explore two.toml -o e2 --json"), 0) << text("err.txt");
  EXPECT_EQ(json("out.txt")["rounds"][0]["band"], "parameter");  // two designs: no discrepancy

  std::ofstream(dir_ / "four.toml") << space("d4.csv", "0.01");
  ASSERT_EQ(sift("explore four.toml -o e4 --json"), 0) << text("err.txt");
  const auto round = json("out.txt")["rounds"][0];
  EXPECT_EQ(round["band"], "total") << round.dump(1);
  EXPECT_TRUE(round["fit"]["discrepancy"].is_object());
  double widest_parameter = 0;
  for (const auto& c : round["candidates"]) {
    ASSERT_TRUE(c["parameter_interval_pp"].is_number()) << c.dump();
    EXPECT_GE(width_of(c), c["parameter_interval_pp"].get<double>() - 1e-9) << c.dump();
    if (!c["has_data"].get<bool>())
      widest_parameter = std::max(widest_parameter, c["parameter_interval_pp"].get<double>());
  }
  const double open = round["widest_without_data_pp"].get<double>();
  ASSERT_GT(open, widest_parameter * 1.01) << round.dump(1);
  // A target above the parameter band's widest but below the total band's: not met.
  std::ofstream(dir_ / "between.toml") << space("d4.csv", std::to_string(0.5 * (open + widest_parameter)));
  ASSERT_EQ(sift("explore between.toml -o eb --json"), 0) << text("err.txt");
  EXPECT_EQ(json("out.txt")["rounds"][0]["stop"], "budget");
}

TEST_F(Explore, BadSpaceFilesExitWithTwoNamingTheField) {
  const std::string head =
      "[explore]\nmodel = \"exponent-constant\"\ncase = \"tiny.toml\"\ndata = [\"d.csv\"]\n";
  const std::string goal = "budget_runs = 1\ntarget_width_pp = 1\n";
  const std::string cands = "[candidates]\ndesigns = [{aperture_x_mm = 3.5, aperture_y_mm = 7}]\n";
  auto bad = [&](const std::string& body, const std::string& field) {
    std::ofstream(dir_ / "bad.toml") << body;
    EXPECT_EQ(sift("explore bad.toml -o o"), 2) << body << text("err.txt");
    EXPECT_NE(text("err.txt").find(field), std::string::npos) << field << ": " << text("err.txt");
  };
  bad(head + goal + "budget = 3\n" + cands, "explore.budget");
  bad(head + "budget_runs = -1\ntarget_width_pp = 1\n" + cands, "explore.budget_runs");
  bad(head + "target_width_pp = 1\n" + cands, "explore.budget_runs");
  bad(head + "budget_runs = 1\ntarget_width_pp = 0\n" + cands, "explore.target_width_pp");
  bad(head + goal + "criterion = \"most_fun\"\n" + cands, "explore.criterion");
  bad(head + goal + "steady_from_s = 0.5\nend_time_s = 0.3\n" + cands, "explore.steady_from_s");
  bad(head + goal + "end_time_s = 0.05\n" + cands, "explore.end_time_s");
  bad(head + goal + "feed_rate = \"per-metre\"\n" + cands, "explore.feed_rate");
  bad("[explore]\nmodel = \"no-such-model\"\ncase = \"tiny.toml\"\n" + goal + cands, "explore.model");
  bad("[explore]\nmodel = \"exponent-constant\"\ncase = \"nope.toml\"\n" + goal + cands, "explore.case");
  bad("[explore]\nmodel = \"exponent-constant\"\ncase = \"tiny.toml\"\ndata = [\"nope.csv\"]\n" + goal +
          cands,
      "explore.data[0]");
  bad("[explore]\nmodel = \"exponent-constant\"\ncase = \"tiny.toml\"\ndata = [\"d.csv\", \"*.h5\"]\n" +
          goal + cands,
      "explore.data[1]");
  bad(head + goal, "[candidates]");
  bad(head + goal + "[candidates]\n", "[candidates]");
  bad(head + goal + cands + "points = 3\n", "candidates.designs");
  bad(head + goal + "[candidates]\ndesigns = [{aperture_x_mm = 3.5}]\n",
      "candidates.designs[0].aperture_y_mm");
  bad(head + goal + "[candidates]\ndesigns = [{aperture_x_mm = 3.5, aperture_y_mm = 7, bar_z_mm = 1}]\n",
      "candidates.designs[0].bar_z_mm");
  bad(head + goal +
          "[candidates]\ndesigns = [{aperture_x_mm = 3.5, aperture_y_mm = 7}, {aperture_x_mm = 3.5, "
          "aperture_y_mm = 7}]\n",
      "candidates.designs[1]");
  // A repeat within a relative 1e-9, with another design between the two.
  bad(head + goal +
          "[candidates]\ndesigns = [{aperture_x_mm = 3.5, aperture_y_mm = 7}, {aperture_x_mm = 4, "
          "aperture_y_mm = 7}, {aperture_x_mm = 3.5000000001, aperture_y_mm = 7}]\n",
      "candidates.designs[2]");
  bad(head + goal + "[candidates]\ndesigns = [{aperture_x_mm = -1, aperture_y_mm = 7}]\n",
      "candidates.designs[0].aperture_x_mm");
  bad(head + goal + "[candidates]\ndesigns = [{aperture_x_mm = 3.5, aperture_y_mm = 50}]\n",
      "candidates.designs[0]");  // no aperture fits along the 52 mm deck
  bad(head + goal + "[candidates]\naperture_x_mm = [3.5, 7]\naperture_y_mm = [3.5, 7]\npoints = 1\n",
      "candidates.points");
  bad(head + goal + "[candidates]\naperture_x_mm = [7, 3.5]\naperture_y_mm = [3.5, 7]\npoints = 2\n",
      "candidates.aperture_x_mm");
  bad(head + goal + "[candidates]\naperture_x_mm = [3.5, 7]\npoints = 2\n", "candidates.aperture_y_mm");
  bad(head + goal +
          "[candidates]\naperture_x_mm = [3.5, 7]\naperture_y_mm = [3.5, 7]\npoints = 2\nopen_area = 1.5\n",
      "candidates.open_area");
  bad(head + goal + cands + "[extra]\n", "extra");
  EXPECT_EQ(sift("explore missing.toml -o o"), 2);
}

}  // namespace
