// `mpirun -np N sift bench`: the bench bed split into N slabs along Y (docs/parallel.md) runs the same
// physics as one process: the same spheres, the same contacts per sphere to within what the rounding of
// the force sums changes over the timed steps, and ghosts present. For 2 and (oversubscribed) 3 ranks.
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

nlohmann::json bench(const std::string& launcher, const fs::path& dir) {
  const std::string cmd = "cd '" + dir.string() + "' && OMP_WAIT_POLICY=passive " + launcher + " '" +
                          SIFT_BINARY +
                          "' bench --particles 3000 --steps 400 --settle-s 0.06 --warm-s 0.01 --threads 1 "
                          "--json > out.json 2> err.txt";
  const int raw = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << cmd;
  std::ifstream in(dir / "out.json");
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

TEST(BenchMpi, SlabsRunTheSameBedAsOneProcess) {
  const fs::path dir = fs::temp_directory_path() / ("sift-bench-mpi-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto one = bench("", dir);
  EXPECT_EQ(one["ranks"], 1);
  const std::string mpirun = std::string("'") + SIFT_MPIEXEC + "' --allow-run-as-root --oversubscribe -np ";
  for (int np : {2, 3}) {
    const auto many = bench(mpirun + std::to_string(np), dir);
    EXPECT_EQ(many["ranks"], np);
    EXPECT_EQ(many["particles"], one["particles"]) << np << " ranks";
    EXPECT_GT(many["ghosts_per_particle"].get<double>(), 0.0) << np << " ranks";
    EXPECT_GT(many["ghost_bytes_per_step_per_rank"].get<double>(), 0.0) << np << " ranks";
    // The same settled bed at the start; over 400 steps the runs differ only by the rounding of the
    // force sums (another order on each part), so the mean contacts per sphere (a pair across an edge
    // counted once) agree to well under a per cent; a lost ghost layer would cut them by the share of
    // spheres near an edge (a tenth and more), a pair counted on both parts raise them by 3-5 %.
    EXPECT_NEAR(many["contacts_per_particle"].get<double>(), one["contacts_per_particle"].get<double>(),
                0.01 * one["contacts_per_particle"].get<double>())
        << np << " ranks";
  }
  fs::remove_all(dir);
}

}  // namespace
