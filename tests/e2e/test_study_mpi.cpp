// `mpirun -np N sift study`: the runs spread over the ranks (run i on rank i mod N), rank 0 analyses;
// the tables are byte for byte those of the single-process study, for 2 and (oversubscribed) 3 ranks.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const char* kTinyCase = R"([deck]
name = "tiny"
aperture_x_mm = 3.5
aperture_y_mm = 3.5
bar_x_mm = 3.0
bar_y_mm = 3.0
length_mm = 52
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
rate_kg_s = 0.004
diameters_mm = [2.0, 3.0, 4.0]
mass_fractions = [0.4, 0.3, 0.3]
zone_length_mm = 15
drop_height_mm = 8
[run]
end_time_s = 0.4
steady_from_s = 0.1
snapshot_every_s = 0.05
checkpoint_every_s = 0.05
seed = 7
)";

std::string slot_case() {
  std::string s = kTinyCase;
  auto put = [&](const std::string& from, const std::string& to) {
    s.replace(s.find(from), from.size(), to);
  };
  put("name = \"tiny\"", "name = \"tiny-ay7\"");
  put("aperture_y_mm = 3.5", "aperture_y_mm = 7");
  put("bar_y_mm = 3.0", "bar_y_mm = 6.0");
  put("length_mm = 52", "length_mm = 65");
  return s;
}

const char* kStudy = R"([study]
name = "tiny-study"
concurrent_runs = 2
threads_per_run = 1
models = ["geometric-constant", "shape-constant"]

[[runs]]
case = "tiny.toml"
seeds = [7, 8]

[[runs]]
case = "slot.toml"
)";

class StudyMpi : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sift-study-mpi-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tiny.toml") << kTinyCase;
    std::ofstream(dir_ / "slot.toml") << slot_case();
    std::ofstream(dir_ / "study.toml") << kStudy;
  }
  void TearDown() override { fs::remove_all(dir_); }
  int run(const std::string& cmd) {
    const std::string full =
        "cd '" + dir_.string() + "' && OMP_WAIT_POLICY=passive " + cmd + " > out.txt 2> err.txt";
    const int raw = std::system(full.c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  std::string text(const std::string& name) const {
    std::ifstream in(dir_ / name);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  fs::path dir_;
};

TEST_F(StudyMpi, RanksGiveTheSingleProcessTables) {
  const std::string sift = std::string("'") + SIFT_BINARY + "'";
  ASSERT_EQ(run(sift + " study study.toml -o one"), 0) << text("err.txt");
  // Root in containers and CI: Open MPI refuses root without the flag; --oversubscribe for 3 ranks on
  // a 2-core machine.
  const std::string mpirun = std::string("'") + SIFT_MPIEXEC + "' --allow-run-as-root --oversubscribe -np ";
  for (const char* np : {"2", "3"}) {
    const std::string out = std::string("ranks") + np;
    ASSERT_EQ(run(mpirun + np + " " + sift + " study study.toml -o " + out), 0) << text("err.txt");
    EXPECT_EQ(text(out + "/study.csv"), text("one/study.csv")) << np << " ranks";
    for (const char* n : {"tiny-seed7", "tiny-seed8", "slot-seed7"}) {
      const auto a = nlohmann::json::parse(text(std::string("one/summaries/") + n + ".json"));
      const auto b = nlohmann::json::parse(text(out + "/summaries/" + n + ".json"));
      EXPECT_EQ(a["classes"], b["classes"]) << n << ", " << np << " ranks";
    }
    EXPECT_TRUE(fs::exists(dir_ / out / "report.html"));
  }
}

}  // namespace
