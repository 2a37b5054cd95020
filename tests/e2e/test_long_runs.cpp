// Opt-in long runs (ctest label `long`; `SIFT_TEST_LABELS=long scripts/test.sh`): full demo-scale screen
// simulations of the aperture-shape series, checked against what the physics requires of them.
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

nlohmann::json run_json(const std::string& args) {
  const fs::path out = fs::temp_directory_path() / ("sift-long-" + std::to_string(getpid()) + ".json");
  const std::string cmd = std::string("'") + SIFT_BINARY + "' " + args + " > '" + out.string() + "'";
  const int raw = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << cmd;
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(out);
  return nlohmann::json::parse(ss.str());
}

// Each demo case of the series, simulated for its full 2 s: the balance closes exactly, spheres larger than
// the 3.5 mm short side never pass, and the finest class (1.5 mm, 43 % of the aperture) mostly passes on a
// 200 mm deck. Passing falls with size from 2 mm up (the 1.5 and 2 mm classes are both near 100 %, within
// their binomial noise of each other).
TEST(LongRuns, DemoSeriesPassingsArePhysical) {
  const fs::path dir = fs::temp_directory_path() / ("sift-long-" + std::to_string(getpid()));
  fs::create_directories(dir);
  for (const char* name : {"demo", "demo_ay7", "demo_ax7"}) {
    const std::string run = (dir / (std::string(name) + ".h5")).string();
    const std::string cmd = std::string("'") + SIFT_BINARY + "' simulate '" + SIFT_SOURCE_DIR +
                            "/data/cases/" + name + ".toml' -o '" + run +
                            "' --quiet --threads 1";  // a few hundred spheres: one thread is fastest
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const auto j = run_json("attempts '" + run + "' --json");
    EXPECT_EQ(j.at("mass_balance_error_kg").get<double>(), 0.0) << name;
    const auto& c = j.at("classes");
    ASSERT_EQ(c.size(), 5u);
    EXPECT_EQ(c[4].at("passed_count").get<std::int64_t>(), 0) << name << ": 4 mm > 3.5 mm never passes";
    EXPECT_GT(c[0].at("percent_passing").get<double>(), 80.0) << name;
    for (std::size_t k = 2; k < 5; ++k)
      EXPECT_LE(c[k].at("percent_passing").get<double>(), c[k - 1].at("percent_passing").get<double>() + 1e-9)
          << name << " class " << k;
  }
  fs::remove_all(dir);
}

// The bed-free probe on the static base deck with vertical drops, 3,000 trials per size (each stopped 0.1 s
// after release: a pass without contact happens in the first fall): passing without contact matches the
// geometric probability (a - d)^2 / p^2 within the 95 % Wilson interval.
TEST(LongRuns, ProbeMatchesTheGeometricProbabilityClosely) {
  const auto j = run_json(std::string("passage '") + SIFT_SOURCE_DIR +
                          "/data/cases/base.toml' --diameters-mm 1,2,3 --trials 3000 --static --vertical "
                          "--max-time-s 0.1 --json");
  for (const auto& r : j.at("results")) {
    const double g = r.at("geometric_probability").get<double>();
    EXPECT_GE(g, r.at("p_no_contact_ci_low").get<double>()) << r.dump();
    EXPECT_LE(g, r.at("p_no_contact_ci_high").get<double>()) << r.dump();
  }
}

}  // namespace
