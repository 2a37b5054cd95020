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

#include "tiny_study.hpp"

namespace fs = std::filesystem;

namespace {

using sift::testing::kTinyCase;

using sift::testing::kStudy;
using sift::testing::slot_case;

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
