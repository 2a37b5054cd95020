// End to end: `sift simulate` on a tiny screen, then `sift attempts`. Checks the exact mass balance,
// determinism for a seed and thread count, that a run killed with SIGKILL and resumed gives the same
// run-file contents as an uninterrupted one, and that bad input exits with status 2.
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

#include "sift/io/run_file.hpp"
#include "tiny_case.hpp"

namespace fs = std::filesystem;

namespace {

using sift::testing::kTinyCase;

class Simulate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sift-sim-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tiny.toml") << kTinyCase;
  }
  void TearDown() override { fs::remove_all(dir_); }

  int sift(const std::string& args, std::string* out = nullptr) {
    const std::string cmd = std::string("cd '") + dir_.string() + "' && OMP_WAIT_POLICY=passive '" +
                            SIFT_BINARY + "' " + args + " > out.txt 2> err.txt";
    const int raw = std::system(cmd.c_str());
    if (out) {
      std::ifstream in(dir_ / "out.txt");
      std::stringstream ss;
      ss << in.rdbuf();
      *out = ss.str();
    }
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// Field by field (the structs have padding), with exact floating-point equality: bit-identical runs.
bool same(const sift::core::FeedEvent& a, const sift::core::FeedEvent& b) {
  return a.time_s == b.time_s && a.particle == b.particle && a.size_class == b.size_class && a.y == b.y &&
         a.mass_kg == b.mass_kg;
}
bool same(const sift::core::AttemptEvent& a, const sift::core::AttemptEvent& b) {
  return a.time_s == b.time_s && a.particle == b.particle && a.size_class == b.size_class && a.x == b.x &&
         a.y == b.y && a.z == b.z && a.normal_speed == b.normal_speed &&
         a.tangential_speed == b.tangential_speed && a.attempt_number == b.attempt_number &&
         a.outcome == b.outcome;
}
bool same(const sift::core::OutflowEvent& a, const sift::core::OutflowEvent& b) {
  return a.time_s == b.time_s && a.particle == b.particle && a.size_class == b.size_class && a.y == b.y &&
         a.mass_kg == b.mass_kg && a.fed_time_s == b.fed_time_s && a.attempts == b.attempts &&
         a.kind == b.kind;
}
template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!same(a[k], b[k])) return false;
  return true;
}

void expect_same_run(const std::string& a, const std::string& b) {
  EXPECT_TRUE(same_bytes(sift::core::read_feed_events(a), sift::core::read_feed_events(b)));
  EXPECT_TRUE(same_bytes(sift::core::read_attempt_events(a), sift::core::read_attempt_events(b)));
  EXPECT_TRUE(same_bytes(sift::core::read_outflow_events(a), sift::core::read_outflow_events(b)));
  const auto ra = sift::core::read_run(a), rb = sift::core::read_run(b);
  ASSERT_EQ(ra.summary.size(), rb.summary.size());
  for (std::size_t k = 0; k < ra.summary.size(); ++k) {
    EXPECT_EQ(ra.summary[k].on_deck_count, rb.summary[k].on_deck_count);
    EXPECT_EQ(ra.summary[k].undersize_count, rb.summary[k].undersize_count);
  }
}

TEST_F(Simulate, MassBalanceIsExactAndAttemptsReportTheKeys) {
  ASSERT_EQ(sift("simulate tiny.toml -o run.h5 --threads 2"), 0);
  std::string out;
  ASSERT_EQ(sift("attempts run.h5 --json", &out), 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("mass_balance_error_kg").get<double>(), 0.0);
  ASSERT_EQ(j.at("classes").size(), 3u);
  std::int64_t fed = 0, passed = 0;
  for (const auto& c : j.at("classes")) {
    for (const char* key : {"diameter_mm", "fed_count", "fed_mass_kg", "passed_count", "passed_mass_kg",
                            "percent_passing", "attempts", "p_single_attempt", "p_ci_low", "p_ci_high",
                            "mean_attempts_to_pass", "attempts_per_m", "along_deck_fraction"})
      EXPECT_TRUE(c.contains(key)) << key;
    fed += c.at("fed_count").get<std::int64_t>();
    passed += c.at("passed_count").get<std::int64_t>();
    EXPECT_EQ(c.at("along_deck_fraction").size(), 10u);
  }
  EXPECT_GT(fed, 50);
  EXPECT_GT(passed, 0);  // the fine class passes within the run
  // The 4 mm class is larger than the 3.5 mm aperture: it can never pass.
  EXPECT_EQ(j.at("classes")[2].at("passed_count").get<std::int64_t>(), 0);
  EXPECT_TRUE(fs::exists(dir_ / "run.xdmf"));  // ParaView sidecar
}

TEST_F(Simulate, SameSeedAndThreadsGiveIdenticalRuns) {
  ASSERT_EQ(sift("simulate tiny.toml -o a.h5 --threads 2 --end-time 0.2"), 0);
  ASSERT_EQ(sift("simulate tiny.toml -o b.h5 --threads 2 --end-time 0.2"), 0);
  expect_same_run(path("a.h5"), path("b.h5"));
  ASSERT_EQ(sift("simulate tiny.toml -o c.h5 --threads 2 --end-time 0.2 --seed 8"), 0);
  EXPECT_FALSE(
      same_bytes(sift::core::read_feed_events(path("a.h5")), sift::core::read_feed_events(path("c.h5"))));
}

TEST_F(Simulate, KilledRunResumesToTheUninterruptedResult) {
  ASSERT_EQ(sift("simulate tiny.toml -o whole.h5 --threads 2"), 0);
  // Start the same run and kill it hard once its first checkpoint is published.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ASSERT_EQ(chdir(dir_.c_str()), 0);
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execl(SIFT_BINARY, SIFT_BINARY, "simulate", "tiny.toml", "-o", "cut.h5", "--threads", "2", "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir_ / "cut.h5") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));  // let it run past the checkpoint
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(fs::exists(dir_ / "cut.h5"));
  const bool killed = WIFSIGNALED(status);
  // The published file is a complete run file as of its last checkpoint.
  EXPECT_LE(sift::core::read_run(path("cut.h5")).end_time_s, 0.4 + 1e-9);
  ASSERT_EQ(sift("simulate tiny.toml -o cut.h5 --threads 2 --resume"), 0);
  expect_same_run(path("whole.h5"), path("cut.h5"));
  if (!killed) GTEST_SKIP() << "the run finished before the kill; resume of a finished run was checked";
}

// A feed dropped from 1 m at 12 m/s hits the deck at ~12.8 m/s, far above the 1 m/s the case declares
// (the default run.max_impact_speed_m_s): its undamped Hertz peak overlap would be ~60 % of the radius,
// and the run stops as the overlap passes 30 % (docs/physics.md, "Blow-ups") with exit 1 and a message
// that names the cause; the run file stays as of its last checkpoint (0.05 s; the first impact comes at
// ~0.08 s). At 6 m/s (~7.4 m/s at the deck) the damped impacts stay below the limit and the run ends.
TEST_F(Simulate, BlowUpStopsWithOneAndKeepsTheLastCheckpoint) {
  std::string text = kTinyCase;
  text.replace(text.find("drop_height_mm = 8"), 18, "drop_height_mm = 1000\ninlet_speed_m_s = 12");
  std::ofstream(dir_ / "blow.toml") << text;
  ASSERT_EQ(sift("simulate blow.toml -o blow.h5 --threads 1"), 1);
  std::ifstream in(dir_ / "err.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string err = ss.str();
  EXPECT_NE(err.find("blew up"), std::string::npos) << err;
  EXPECT_NE(err.find("the deck overlap by"), std::string::npos) << err;
  EXPECT_NE(err.find("Declare run.max_impact_speed_m_s of at least"), std::string::npos) << err;
  EXPECT_NE(err.find("keeps its last checkpoint"), std::string::npos) << err;
  const double t = sift::core::last_checkpoint_time(path("blow.h5"));
  // Checkpoints fall on whole steps: within one automatic step (under 1e-5 s here) of their times.
  EXPECT_GE(t, 0.05 - 1e-5);
  EXPECT_LT(t, 0.08);
  EXPECT_NO_THROW(sift::core::read_run(path("blow.h5")));
}

TEST_F(Simulate, BadInputExitsWithTwo) {
  EXPECT_EQ(sift("simulate missing.toml -o x.h5"), 2);
  std::ofstream(dir_ / "bad.toml") << std::string(kTinyCase).replace(
      std::string(kTinyCase).find("bar_x_mm = 3.0"), 14, "bar_x_mm = -3.0");
  EXPECT_EQ(sift("simulate bad.toml -o x.h5"), 2);
  std::ifstream err(dir_ / "err.txt");
  std::stringstream ss;
  ss << err.rdbuf();
  EXPECT_NE(ss.str().find("deck.bar_x_mm"), std::string::npos) << ss.str();
  EXPECT_EQ(sift("simulate tiny.toml -o x.h5 --threads -1"), 2);  // 0 is the default: one per idle core
  EXPECT_EQ(sift("attempts missing.h5"), 2);
}

}  // namespace

// `sift bench` on a small bed: the JSON keys docs/user-guide.md promises, sane values, and the pruned pair
// list as a pure performance switch: with it off the contact statistics are exactly those with it on.
TEST_F(Simulate, BenchReportsTheKeysAndPruningChangesNoResult) {
  const std::string args = "bench --particles 360 --steps 600 --settle-s 0.01 --warm-s 0.01 --json";
  std::string on, off;
  ASSERT_EQ(sift(args, &on), 0);
  ASSERT_EQ(sift(args + " --prune-interval 0", &off), 0);
  const auto a = nlohmann::json::parse(on), b = nlohmann::json::parse(off);
  for (const char* key :
       {"particle_steps_per_s", "contacts_per_particle", "peak_memory_bytes", "threads", "time_step_s"})
    EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_EQ(a["particles"], 360);
  EXPECT_EQ(a["threads"], 1);
  EXPECT_DOUBLE_EQ(a["time_step_s"].get<double>(), 1e-6);
  EXPECT_GT(a["particle_steps_per_s"].get<double>(), 0.0);
  EXPECT_GT(a["contacts_per_particle"].get<double>(), 0.1);  // a bed, not a gas
  EXPECT_GT(a["prunings"].get<int>(), 0);
  EXPECT_EQ(b["prunings"].get<int>(), 600);  // off: every step tests the whole Verlet list
  for (const char* key : {"contacts_per_particle", "contacts_per_particle_min", "contacts_per_particle_max"})
    EXPECT_EQ(a[key].get<double>(), b[key].get<double>()) << key;
  EXPECT_EQ(sift(args + " --prune-interval -1"), 2);
}

// `sift bench --case`: the screen run of a case timed over a window of its bed. The bed is made once into
// the state file and reused (the file is not changed by a bench, and the window from it is the same run:
// the same steps, spheres and list builds); bad input exits 2 naming the flag.
TEST_F(Simulate, CaseBenchTimesAWindowOfTheBedAndKeepsTheBed) {
  const std::string args =
      "bench --case tiny.toml --from-s 0.1 --window-s 0.02 --state-file bed.h5 --threads 1 --json";
  std::string first, second;
  ASSERT_EQ(sift(args, &first), 0);
  const auto bed = [&] {
    std::ifstream in(path("bed.h5"), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string made = bed();
  ASSERT_FALSE(made.empty());
  EXPECT_NEAR(sift::core::last_checkpoint_time(path("bed.h5")), 0.1, 1e-5);  // where the window starts
  ASSERT_EQ(sift(args, &second), 0);
  EXPECT_EQ(bed(), made);
  const auto a = nlohmann::json::parse(first), b = nlohmann::json::parse(second);
  for (const char* key :
       {"particle_steps_per_s", "particles", "steps", "threads", "time_step_s", "wall_time_s",
        "neighbor_builds", "peak_memory_bytes", "from_s", "window_s", "wall_s_per_simulated_s"})
    EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_EQ(a["steps"].get<std::int64_t>(), std::llround(0.12 / a["time_step_s"].get<double>()) -
                                                std::llround(0.1 / a["time_step_s"].get<double>()));
  EXPECT_GT(a["particles"].get<double>(), 10.0);  // a bed on the deck by 0.1 s
  EXPECT_EQ(a["particles"].get<double>(), b["particles"].get<double>());
  EXPECT_EQ(a["neighbor_builds"], b["neighbor_builds"]);
  EXPECT_GT(a["particle_steps_per_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(a["wall_s_per_simulated_s"].get<double>(), a["wall_time_s"].get<double>() / 0.02);
  EXPECT_EQ(a["deck"], "tiny");
  // Without a state file the bed is made in a scratch file and removed.
  ASSERT_EQ(sift("bench --case tiny.toml --from-s 0.02 --window-s 0.005 --json"), 0);
  EXPECT_EQ(sift("bench --case tiny.toml --window-s 0 --state-file bed.h5"), 2);
  EXPECT_EQ(sift("bench --case tiny.toml --from-s -1 --state-file bed.h5"), 2);
  EXPECT_EQ(sift("bench --case tiny.toml --from-s 0.05 --state-file bed.h5"), 2);  // before the bed's time
  EXPECT_EQ(sift("bench --case tiny.toml --particles 100"), 2);
  EXPECT_EQ(sift("bench --window-s 0.1"), 2);  // a window needs a case
  EXPECT_EQ(sift("bench --case missing.toml"), 2);
  std::ofstream(path("other.toml")) << std::string(kTinyCase) + "# another case\n";
  EXPECT_EQ(sift("bench --case other.toml --from-s 0.1 --state-file bed.h5"), 2);  // not its bed
  EXPECT_EQ(bed(), made);
  // The copies the windows ran on are gone with everything their writers put beside them.
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_NE(e.path().filename().string().rfind(".bench-", 0), 0u) << e.path();
}
