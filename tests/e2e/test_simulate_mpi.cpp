// `mpirun -np N sift simulate`: one screen over N ranks (docs/parallel.md, "One screen over ranks") gives a
// run file that `sift attempts` reads as any other: the mass balance exact, the passing per class within
// the counting noise of the one-rank run, and a checkpoint written on 2 ranks resuming on 1 (no mpirun) and
// on 3 (oversubscribed); one rank under mpirun is the plain run bit for bit. Too many ranks exit 2.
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

namespace fs = std::filesystem;

namespace {

// The demo strip fed four times as fast, with a steady window inside a short run.
const char* kCase = R"([deck]
aperture_x_mm = 3.5
aperture_y_mm = 3.5
bar_x_mm = 3
bar_y_mm = 3
length_mm = 200
width_mm = 13
thickness_mm = 1.0
incline_deg = 15
[vibration]
amplitude_mm = 1.0
frequency_hz = 20
angle_deg = 45
[material]
density_kg_m3 = 2500
young_pa = 1e7
poisson = 0.29
sliding_friction = 0.3
rolling_friction = 0.002
damping_s = 5.85e-5
[deck_contact]
sliding_friction = 0.3
rolling_friction = 0.002
damping_s = 5.85e-5
[feed]
rate_kg_s = 0.08
diameters_mm = [1.5, 2, 2.5, 3, 4]
mass_fractions = [0.2, 0.2, 0.2, 0.2, 0.2]
zone_start_mm = 0
zone_length_mm = 30
drop_height_mm = 15
inlet_speed_m_s = 0.2
[run]
end_time_s = 0.5
steady_from_s = 0.1
snapshot_every_s = 0.1
checkpoint_every_s = 0.1
time_step_s = 1e-5
skin_mm = 0.5
segments = 4
seed = 3
)";

class SimulateMpi : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sift-simulate-mpi-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "case.toml") << kCase;
  }
  void TearDown() override { fs::remove_all(dir_); }
  int run(const std::string& launcher, const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && OMP_WAIT_POLICY=passive " + launcher + " '" +
                            SIFT_BINARY + "' " + args + " > out.txt 2> err.txt";
    const int raw = std::system(cmd.c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  std::string mpirun(int np) const {
    return std::string("'") + SIFT_MPIEXEC + "' --allow-run-as-root --oversubscribe -np " +
           std::to_string(np);
  }
  std::string text(const std::string& name) const {
    std::ifstream in(dir_ / name);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  nlohmann::json attempts(const std::string& run_file) {
    EXPECT_EQ(run("", "attempts " + run_file + " --json"), 0) << text("err.txt");
    return nlohmann::json::parse(text("out.txt"));
  }
  fs::path dir_;
};

void expect_same_process(const nlohmann::json& a, const nlohmann::json& b, const std::string& what) {
  EXPECT_EQ(b["mass_balance_error_kg"].get<double>(), 0.0) << what;
  ASSERT_EQ(a["classes"].size(), b["classes"].size());
  for (std::size_t k = 0; k < a["classes"].size(); ++k) {
    const auto& x = a["classes"][k];
    const auto& y = b["classes"][k];
    const double nx = x["fed_count"].get<double>(), ny = y["fed_count"].get<double>();
    EXPECT_NEAR(ny, nx, 0.05 * nx + 5) << what << ": the feed rate is the case's";
    // Runs on two layouts sum forces in another order and part after a few thousand steps: two samples
    // of one process. 4 standard errors of the difference of the two fractions passed of all fed.
    const double px = x["passed_count"].get<double>() / nx, py = y["passed_count"].get<double>() / ny;
    const double se = std::sqrt(std::max(px * (1 - px), 0.01) / nx + std::max(py * (1 - py), 0.01) / ny);
    EXPECT_NEAR(py, px, 4 * se) << what << ", class " << x["diameter_mm"];
  }
}

TEST_F(SimulateMpi, TwoRanksRunTheScreenOfOneAndCheckpointsCrossLayouts) {
  ASSERT_EQ(run("", "simulate case.toml -o one.h5 --threads 1 --quiet"), 0) << text("err.txt");
  ASSERT_EQ(run(mpirun(2), "simulate case.toml -o two.h5 --threads 1 --quiet"), 0) << text("err.txt");
  EXPECT_NE(text("err.txt").find("2 ranks x 1 threads"), std::string::npos) << text("err.txt");
  // One rank under mpirun is the plain run, bit for bit (the same tables, so the same statistics).
  ASSERT_EQ(run(mpirun(1), "simulate case.toml -o np1.h5 --threads 1 --quiet"), 0) << text("err.txt");
  EXPECT_EQ(attempts("np1.h5")["classes"], attempts("one.h5")["classes"]);
  const auto one = attempts("one.h5"), two = attempts("two.h5");
  EXPECT_EQ(one["mass_balance_error_kg"].get<double>(), 0.0);
  expect_same_process(one, two, "2 ranks");
  double passed = 0;
  for (const auto& c : two["classes"]) passed += c["passed_count"].get<double>();
  EXPECT_GT(passed, 200);

  // Written on 2 ranks to 0.3 s, resumed to 0.5 s on 1 rank and on 3.
  ASSERT_EQ(run(mpirun(2), "simulate case.toml -o cut.h5 --end-time 0.3 --threads 1 --quiet"), 0)
      << text("err.txt");
  fs::copy_file(dir_ / "cut.h5", dir_ / "cut3.h5");
  ASSERT_EQ(run("", "simulate case.toml -o cut.h5 --resume --threads 1 --quiet"), 0) << text("err.txt");
  ASSERT_EQ(run(mpirun(3), "simulate case.toml -o cut3.h5 --resume --threads 1 --quiet"), 0)
      << text("err.txt");
  EXPECT_NE(text("err.txt").find("resuming"), std::string::npos) << text("err.txt");
  expect_same_process(one, attempts("cut.h5"), "2 ranks, then 1");
  expect_same_process(one, attempts("cut3.h5"), "2 ranks, then 3");
}

TEST_F(SimulateMpi, TooManyRanksExitWithTwoNamingTheLimit) {
  // 40 slabs of at least two halos (2 (4 mm + 0.5 mm)) do not fit on 200 mm: exit 2 naming the ranks.
  EXPECT_EQ(run(mpirun(40), "simulate case.toml -o many.h5 --threads 1 --quiet"), 2) << text("err.txt");
  EXPECT_NE(text("err.txt").find("ranks"), std::string::npos) << text("err.txt");
  EXPECT_NE(text("err.txt").find("at most"), std::string::npos) << text("err.txt");
}

}  // namespace
