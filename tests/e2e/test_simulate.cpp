// End to end: `sift simulate` on a tiny screen, then `sift attempts`. Checks the exact mass balance,
// determinism for a seed and thread count, that a run killed with SIGKILL and resumed gives the same
// run-file contents as an uninterrupted one, and that bad input exits with status 2.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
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

// The stop rule (run.stop_when_ci_pp; docs/physics.md, "Stopping when the answer is known"). The tiny case
// run longer from a later window (its outflow is within 5 % of the feed from about 1 s), with a target its
// two passable classes (2 and 3 mm, below the 3.5 mm apertures) reach well before the end time: at
// 1.75 s of 3 s when written, the 3 mm class's interval the last to narrow.
constexpr double kStopEnd = 3, kStopFrom = 0.5, kStopTarget = 15;
std::string long_case() {
  std::string text = kTinyCase;
  text.replace(text.find("end_time_s = 0.4"), 16, "end_time_s = 3");
  text.replace(text.find("steady_from_s = 0.1"), 19, "steady_from_s = 0.5");
  return text;
}
std::string stop_case(const std::string& target) {
  return long_case() + "stop_when_ci_pp = " + target + "\n";  // [run] is the last section
}
class StopRule : public Simulate {
 protected:
  nlohmann::json attempts_json(const std::string& run) {
    std::string out;
    EXPECT_EQ(sift("attempts " + run + " --json", &out), 0) << run;
    return nlohmann::json::parse(out);
  }
  std::string err_text() const {
    std::ifstream in(dir_ / "err.txt");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
};

TEST_F(StopRule, EndsTheRunOnceEveryPassableIntervalIsNarrow) {
  std::ofstream(dir_ / "stop.toml") << stop_case(std::to_string(kStopTarget));
  ASSERT_EQ(sift("simulate stop.toml -o stop.h5 --threads 2"), 0);
  EXPECT_NE(err_text().find("stopped by run.stop_when_ci_pp"), std::string::npos) << err_text();
  const auto j = attempts_json("stop.h5");
  ASSERT_TRUE(j.at("stopped_by_rule").get<bool>());
  const double t = j.at("stop_time_s").get<double>();
  EXPECT_EQ(j.at("stop_when_ci_pp").get<double>(), kStopTarget);
  EXPECT_EQ(j.at("case_end_time_s").get<double>(), kStopEnd);
  // Inside the steady window, before the end time, at a checkpoint (every 0.05 s).
  EXPECT_GT(t, kStopFrom);
  EXPECT_LT(t, kStopEnd - 0.05 + 1e-3);
  EXPECT_EQ(sift::core::last_checkpoint_time(path("stop.h5")), t);
  // Finished for sift study and sift explore, although its last checkpoint is before the end time.
  const double dt = sift::core::read_run(path("stop.h5")).time_step_s;
  EXPECT_TRUE(sift::core::run_finished(path("stop.h5"), kStopEnd, dt));
  EXPECT_FALSE(fs::exists(dir_ / "stop.h5.partial"));
  // Checkpoints come every whole number of steps nearest 0.05 s, not at exact multiples of it.
  EXPECT_NEAR(t / 0.05, std::round(t / 0.05), 0.01) << t;
  // The statistics are over the window actually simulated, and show what stopped it.
  EXPECT_EQ(j.at("end_time_s").get<double>(), t);
  EXPECT_NEAR(j.at("steady_window").at("window_s").get<double>(), t - kStopFrom, 1e-12);
  EXPECT_TRUE(j.at("steady_window").at("steady_within_5_percent").get<bool>());
  EXPECT_EQ(j.at("mass_balance_error_kg").get<double>(), 0.0);
  int passable = 0;
  for (const auto& c : j.at("classes")) {
    if (!(c.at("diameter_mm").get<double>() < 3.5)) continue;
    ++passable;
    const double half =
        (c.at("percent_passing_ci_high").get<double>() - c.at("percent_passing_ci_low").get<double>()) / 2;
    EXPECT_LT(half, kStopTarget) << c.at("diameter_mm");
    EXPECT_GT(c.at("leaving_count").get<double>(), 0) << c.at("diameter_mm");
  }
  EXPECT_EQ(passable, 2);
  std::string table;
  ASSERT_EQ(sift("attempts stop.h5", &table), 0);
  EXPECT_NE(table.find("stopped by run.stop_when_ci_pp = 15 pp"), std::string::npos) << table;
  // The rule changes no event: the stopped run is the run without the rule ended at the stop time.
  std::ofstream(dir_ / "long.toml") << long_case();
  ASSERT_EQ(sift("simulate long.toml -o cut.h5 --threads 2 --end-time " + nlohmann::json(t).dump()), 0);
  expect_same_run(path("stop.h5"), path("cut.h5"));
  EXPECT_FALSE(attempts_json("cut.h5").at("stopped_by_rule").get<bool>());
}

// Without the key, the run goes to its end time as before; a target it never reaches changes nothing
// either (same events, no mark): the rule only reads what the run writes.
TEST_F(StopRule, AbsentOrNeverMetLeavesTheRunAsItWas) {
  ASSERT_EQ(sift("simulate tiny.toml -o plain.h5 --threads 2"), 0);
  std::string text = kTinyCase;
  std::ofstream(dir_ / "never.toml") << text + "stop_when_ci_pp = 0.001\n";
  ASSERT_EQ(sift("simulate never.toml -o never.h5 --threads 2"), 0);
  expect_same_run(path("plain.h5"), path("never.h5"));
  for (const char* run : {"plain.h5", "never.h5"}) {
    const auto j = attempts_json(run);
    EXPECT_FALSE(j.at("stopped_by_rule").get<bool>()) << run;
    EXPECT_TRUE(j.at("stop_time_s").is_null()) << run;
    EXPECT_NEAR(j.at("end_time_s").get<double>(), 0.4, 1e-4) << run;
    EXPECT_FALSE(sift::core::run_stop(path(run)).stopped_by_rule) << run;
    EXPECT_TRUE(sift::core::run_finished(path(run), 0.4, sift::core::read_run(path(run)).time_step_s)) << run;
  }
  EXPECT_TRUE(attempts_json("plain.h5").at("stop_when_ci_pp").is_null());
  EXPECT_EQ(attempts_json("never.h5").at("stop_when_ci_pp").get<double>(), 0.001);
}

TEST_F(StopRule, OutOfRangeExitsWithTwoNamingTheKeyAndRange) {
  for (const char* bad : {"0", "-1", "50.5", "\"two\""}) {
    std::ofstream(dir_ / "bad.toml") << stop_case(bad);
    EXPECT_EQ(sift("simulate bad.toml -o x.h5"), 2) << bad;
    const std::string err = err_text();
    EXPECT_NE(err.find("run.stop_when_ci_pp"), std::string::npos) << err;
    if (std::string(bad) != "\"two\"") {
      EXPECT_NE(err.find("(0, 50]"), std::string::npos) << err;
    }
    EXPECT_FALSE(fs::exists(dir_ / "x.h5"));
  }
  std::ofstream(dir_ / "edge.toml") << stop_case("50");  // the closed end is allowed
  EXPECT_EQ(sift("simulate edge.toml -o x.h5 --end-time 0.05"), 0) << err_text();
}

// --resume of a stopped run does not continue it (with a later --end-time neither), and leaves the same
// file; a run cut short before its stop and resumed stops where the uninterrupted one did, with the same
// events (the rule's window is read back from the file at --resume).
TEST_F(StopRule, ResumeOfAStoppedRunDoesNothingMoreAndACutRunStopsAsTheWholeOne) {
  std::ofstream(dir_ / "stop.toml") << stop_case(std::to_string(kStopTarget));
  ASSERT_EQ(sift("simulate stop.toml -o stop.h5 --threads 2"), 0);
  const double t = sift::core::run_stop(path("stop.h5")).stop_time_s;
  ASSERT_LT(t, kStopEnd);
  fs::copy_file(dir_ / "stop.h5", dir_ / "before.h5");
  ASSERT_EQ(sift("simulate stop.toml -o stop.h5 --threads 2 --resume"), 0);
  EXPECT_NE(err_text().find("not continued"), std::string::npos) << err_text();
  ASSERT_EQ(sift("simulate stop.toml -o stop.h5 --threads 2 --resume --end-time 3"), 0);
  expect_same_run(path("before.h5"), path("stop.h5"));
  EXPECT_EQ(sift::core::last_checkpoint_time(path("stop.h5")), t);
  EXPECT_TRUE(sift::core::run_stop(path("stop.h5")).stopped_by_rule);
  EXPECT_EQ(sift::core::run_stop(path("stop.h5")).stop_time_s, t);
  EXPECT_EQ(sift::core::read_run(path("stop.h5")).end_time_s, t);
  EXPECT_FALSE(fs::exists(dir_ / "stop.h5.partial"));

  // Cut at a checkpoint inside the window before the stop, then resumed to the case's end time.
  const double cut = std::round((t - 0.05) / 0.05) * 0.05;
  ASSERT_GT(cut, 0.0);
  ASSERT_EQ(sift("simulate stop.toml -o cut.h5 --threads 2 --end-time " + nlohmann::json(cut).dump()), 0);
  EXPECT_FALSE(sift::core::run_stop(path("cut.h5")).stopped_by_rule);
  ASSERT_EQ(
      sift("simulate stop.toml -o cut.h5 --threads 2 --resume --end-time " + nlohmann::json(kStopEnd).dump()),
      0);
  EXPECT_TRUE(sift::core::run_stop(path("cut.h5")).stopped_by_rule);
  EXPECT_EQ(sift::core::run_stop(path("cut.h5")).stop_time_s, t);
  expect_same_run(path("before.h5"), path("cut.h5"));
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
