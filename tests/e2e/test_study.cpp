// End to end: `sift study` on two tiny decks (a square and a slot), one with two seeds. Checks the
// outputs it promises, that `sift fit DIR/study.csv` reproduces the study's fits, that a study killed
// mid-run resumes without redoing finished runs and ends with the tables of an uninterrupted study, and
// that bad study files exit with status 2 naming the field.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "sift_dir.hpp"
#include "tiny_study.hpp"

namespace fs = std::filesystem;

namespace {

using sift::testing::kTinyCase;

using sift::testing::kStudy;
using sift::testing::slot_case;

class Study : public sift::testing::SiftDir {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sift-study-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tiny.toml") << kTinyCase;
    std::ofstream(dir_ / "slot.toml") << slot_case();
    std::ofstream(dir_ / "study.toml") << kStudy;
  }
  void TearDown() override { fs::remove_all(dir_); }
};

TEST_F(Study, RunsAnalysesAndItsCsvReproducesTheFits) {
  ASSERT_EQ(sift("study study.toml -o out --progress-every 1"), 0) << text("err.txt");
  for (const char* f :
       {"study.json", "study.csv", "bed.csv", "report.html", "fits/summary.json",
        "fits/geometric-constant.json", "fits/shape-constant.json", "summaries/tiny-seed7.json",
        "summaries/tiny-seed8.json", "summaries/slot-seed7.json"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  const auto study = json("out/study.json");
  ASSERT_EQ(study["runs"].size(), 3u);
  ASSERT_EQ(study["seed_spread"].size(), 1u);  // the tiny case has two seeds
  EXPECT_EQ(study["seed_spread"][0]["classes"].size(), 3u);
  for (const auto& r : study["runs"]) {
    EXPECT_TRUE(r["steady_window"].contains("outflow_to_feed"));
    EXPECT_EQ(r["mass_balance_error_kg"].get<double>(), 0.0);
  }
  // The bed beside the fit input: a header and one row per segment and class of each fitted design.
  const std::string bed = text("out/bed.csv");
  EXPECT_EQ(bed.rfind("design,segment,segment_centre_mm,diameter_mm,attempts_per_m,holdup_kg_m2,", 0), 0u);
  EXPECT_NE(bed.find("\ntiny,1,"), std::string::npos) << bed.substr(0, 400);
  EXPECT_NE(bed.find("\ntiny-ay7,1,"), std::string::npos) << bed.substr(0, 400);
  const auto summary = json("out/summaries/tiny-seed7.json");
  EXPECT_TRUE(summary["classes"][0].contains("hazard"));
  EXPECT_TRUE(summary["classes"][0].contains("p_dispersion"));
  // A prediction from the study's fit carries 95 % intervals (calibration/bands.hpp; coverage is tested
  // in tests/calibration/test_bands.cpp): every class's and the partition's.
  ASSERT_EQ(sift("predict out/fits/shape-constant.json slot.toml --json"), 0) << text("err.txt");
  const auto pred = json("out.txt");
  EXPECT_TRUE(pred["intervals"].get<bool>());
  for (const auto& c : pred["classes"]) {
    ASSERT_TRUE(c.contains("percent_passing_ci_low"));
    EXPECT_LE(c["percent_passing_ci_low"].get<double>(), c["percent_passing"].get<double>() + 1e-9);
    EXPECT_GE(c["percent_passing_ci_high"].get<double>(), c["percent_passing"].get<double>() - 1e-9);
    EXPECT_EQ(c["along_deck_fraction_ci_low"].size(), c["along_deck_fraction"].size());
  }
  EXPECT_TRUE(pred.contains("d50_mm_ci_low"));
  // Parameters set by hand have no covariance: no intervals.
  ASSERT_EQ(sift("predict --model geometric-constant slot.toml --json"), 0);
  EXPECT_FALSE(json("out.txt")["intervals"].get<bool>());
  // The summaries are the study's record: with the run files gone (another machine), a second call
  // redoes nothing and analyses the same numbers.
  const std::string csv = text("out/study.csv");
  for (const char* n : {"tiny-seed7", "tiny-seed8", "slot-seed7"})
    fs::remove(dir_ / "out/runs" / (std::string(n) + ".h5"));
  ASSERT_EQ(sift("study study.toml -o out"), 0) << text("err.txt");
  EXPECT_EQ(text("err.txt").find("starting"), std::string::npos) << text("err.txt");
  EXPECT_EQ(text("out/study.csv"), csv);
  // The CSV holds the two fitted designs (first seeds); fitting it gives the study's parameters.
  ASSERT_EQ(sift("fit out/study.csv --model shape-constant -o refit.json --json"), 0) << text("err.txt");
  const auto refit = json("out.txt");
  const auto fit = json("out/fits/shape-constant.json");
  for (auto it = fit["parameters"].begin(); it != fit["parameters"].end(); ++it) {
    const double a = it.value()["value"].get<double>();
    const double b = refit["parameters"][it.key()]["value"].get<double>();
    // The same data, the same optimiser and start: only the CSV's decimal rounding of counts (exact for
    // whole counts) stands between them.
    EXPECT_NEAR(b, a, 1e-6 * std::abs(a)) << it.key();
  }
  // `sift fit` reads the study's summaries too (the fitted designs' first seeds): the same fit.
  ASSERT_EQ(sift("fit out/summaries/tiny-seed7.json out/summaries/slot-seed7.json --model shape-constant "
                 "-o refit2.json --json"),
            0)
      << text("err.txt");
  const auto from_summaries = json("out.txt");
  for (auto it = fit["parameters"].begin(); it != fit["parameters"].end(); ++it)
    EXPECT_NEAR(from_summaries["parameters"][it.key()]["value"].get<double>(),
                it.value()["value"].get<double>(), 1e-6 * std::abs(it.value()["value"].get<double>()))
        << it.key();
}

TEST_F(Study, KilledStudyResumesWithoutRedoingFinishedRuns) {
  ASSERT_EQ(sift("study study.toml -o whole"), 0) << text("err.txt");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    setpgid(0, 0);  // its own group, so that the kill reaches its runs as a terminal's ^C would
    ASSERT_EQ(chdir(dir_.c_str()), 0);
    setenv("OMP_WAIT_POLICY", "passive", 1);
    const int fd = open("/dev/null", O_WRONLY);
    dup2(fd, 2);
    execl(SIFT_BINARY, SIFT_BINARY, "study", "study.toml", "-o", "cut", static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(child, child);
  // Kill once the first run has finished and another has published a checkpoint.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  auto ready = [&] {
    int published = 0, finished = 0;
    for (const char* n : {"tiny-seed7", "tiny-seed8", "slot-seed7"}) {
      const fs::path h5 = dir_ / "cut/runs" / (std::string(n) + ".h5");
      if (fs::exists(h5)) ++published;
      if (fs::exists(h5) && !fs::exists(h5.string() + ".partial")) ++finished;
    }
    return finished >= 1 && published >= 2;
  };
  while (!ready() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(-child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  const bool killed = WIFSIGNALED(status);
  ASSERT_EQ(sift("study study.toml -o cut"), 0) << text("err.txt");
  const std::string log = text("err.txt");
  if (killed) {
    EXPECT_NE(log.find("finished before"), std::string::npos) << log;
  }
  // Same tables as the uninterrupted study (the per-class statistics; wall times differ).
  for (const char* n : {"tiny-seed7", "tiny-seed8", "slot-seed7"}) {
    auto a = json(std::string("whole/summaries/") + n + ".json");
    auto b = json(std::string("cut/summaries/") + n + ".json");
    EXPECT_EQ(a["classes"], b["classes"]) << n;
  }
  EXPECT_EQ(text("whole/study.csv"), text("cut/study.csv"));
  if (!killed) GTEST_SKIP() << "the study finished before the kill";
}

TEST_F(Study, BadStudyFilesExitWithTwoNamingTheField) {
  auto bad = [&](const std::string& body, const std::string& field) {
    std::ofstream(dir_ / "bad.toml") << body;
    EXPECT_EQ(sift("study bad.toml -o o"), 2) << body;
    EXPECT_NE(text("err.txt").find(field), std::string::npos) << text("err.txt");
  };
  bad("[study]\nname = \"x\"\nthreads = 2\n[[runs]]\ncase = \"tiny.toml\"\n", "study.threads");
  bad("[study]\nname = \"x\"\n", "[[runs]]");
  bad("[study]\nname = \"x\"\n[[runs]]\ncase = \"nope.toml\"\n", "runs[0].case");
  bad("[study]\nname = \"x\"\n[[runs]]\ncase = \"tiny.toml\"\nseeds = [1, -1]\n", "runs[0].seeds[1]");
  bad("[study]\nname = \"x\"\n[[runs]]\ncase = \"tiny.toml\"\nseeds = [3, 3]\n", "runs[0].seeds");
  bad("[study]\nname = \"x\"\nmodels = [\"no-such-model\"]\n[[runs]]\ncase = \"tiny.toml\"\n",
      "no-such-model");
  bad("[study]\n[[runs]]\ncase = \"tiny.toml\"\n", "study.name");
  bad("[studdy]\nname = \"x\"\n", "studdy");
  EXPECT_EQ(sift("study missing.toml -o o"), 2);
}

}  // namespace
