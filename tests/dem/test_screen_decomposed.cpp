// One screen over parts (docs/parallel.md, "One screen over ranks"): the parts run as threads through a
// ThreadTransport, so these checks run in every build. Against the undivided run of the same case: the mass
// balance is exact on every layout, every sphere that left is in the run file once, the passings agree
// within their counting noise, a layout repeats itself bit for bit, and a checkpoint written on 2 parts
// resumes on 1, 2 and 3 (on 2 exactly as the uninterrupted run).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "../common/case_toml.hpp"
#include "sift/dem/screen_simulation.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"
#include "thread_transport.hpp"

namespace {

namespace fs = std::filesystem;
using sift::core::ClassSummary;
using sift::core::RunData;

// A 200 mm strip of the base deck fed fast enough for a bed of ~1,000 spheres within 0.15 s (15,000 steps:
// the parts meet several times a step, which is what this test costs).
const std::string kCase = sift::test::kBaseDeckToml + sift::test::kReferencePhysicsToml + R"(
[feed]
rate_kg_s = 0.1
diameters_mm = [1.5, 2.5, 3, 4]
mass_fractions = [0.25, 0.25, 0.25, 0.25]
zone_start_mm = 0
zone_length_mm = 30
drop_height_mm = 10
inlet_speed_m_s = 0.2
[run]
end_time_s = 0.15
steady_from_s = 0.05
snapshot_every_s = 0.05
checkpoint_every_s = 0.05
time_step_s = 1e-5   # two thirds of the stability limit: the layouts' logic, not the contact's accuracy
skin_mm = 0.5
segments = 4
seed = 5
)";

sift::core::Case the_case() {
  auto c = sift::core::parse_case(kCase);
  c.design.length = 0.2;
  return c;
}

struct Outcome {
  std::vector<ClassSummary> summary;
  RunData run;
  std::vector<sift::core::OutflowEvent> outflow;
  std::vector<sift::core::AttemptEvent> attempts;
  std::vector<std::byte> checkpoint;  // the state at `checkpoint_at`, when asked
  std::vector<double> bounds;
};

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("sift-decomposed-" + std::to_string(getpid()) + "-" + name + ".h5");
}

/// What left the deck, by the summary.
std::int64_t left_of(const Outcome& o) {
  std::int64_t left = 0;
  for (const auto& k : o.summary) left += k.undersize_count + k.oversize_count;
  return left;
}

/// Runs the case on `parts` parts (threads; 1: undivided) to `end`, from `start` if given (a state saved on
/// any layout), saving the state at `checkpoint_at` (< 0: never) on the way.
Outcome run_on(int parts, double end, const std::vector<std::byte>& start = {}, double checkpoint_at = -1) {
  const auto c = the_case();
  const fs::path path =
      temp(std::to_string(parts) + "-" + std::to_string(end) + "-" + std::to_string(start.size()));
  Outcome out;
  sift::test::ThreadHub hub(parts);
  std::vector<std::thread> threads;
  for (int r = 0; r < parts; ++r)
    threads.emplace_back([&, r] {
      sift::test::ThreadTransport t(hub, r);
      sift::dem::ScreenSimulation sim(c, 1, c.run.seed, parts > 1 ? &t : nullptr);
      std::unique_ptr<sift::core::RunFileWriter> w;
      if (r == 0)
        w = std::make_unique<sift::core::RunFileWriter>(path.string(), c, c.run.seed, c.run.time_step_s);
      if (!start.empty()) sim.load(start);
      if (checkpoint_at > 0) {
        sim.run_to(checkpoint_at, w.get(), {});
        auto blob = sim.save();
        if (r == 0) out.checkpoint = blob;
      }
      sim.run_to(end, w.get(), {});
      auto s = sim.summary();
      if (r == 0) {
        out.summary = s;
        out.bounds = sim.slab_bounds();
        w->finish();
      }
    });
  for (auto& t : threads) t.join();
  out.run = sift::core::read_run(path.string());
  out.outflow = sift::core::read_outflow_events(path.string());
  out.attempts = sift::core::read_attempt_events(path.string());
  fs::remove(path);
  return out;
}

/// `before`: what had left before the run file was started (a resumed run's file holds what left after).
void expect_exact_balance(const Outcome& o, const std::string& what, std::int64_t before = 0) {
  std::int64_t left = 0;
  for (const auto& k : o.summary) {
    EXPECT_EQ(k.fed_count, k.undersize_count + k.oversize_count + k.on_deck_count)
        << what << ", class " << k.diameter;
    left += k.undersize_count + k.oversize_count;
  }
  EXPECT_GT(left, 30) << what;
  // Every sphere that left is in the run file once, with the feed time part 0 gave it.
  EXPECT_EQ(static_cast<std::int64_t>(o.outflow.size()), left - before) << what;
  std::vector<std::uint64_t> ids;
  for (const auto& e : o.outflow) {
    ids.push_back(e.particle);
    EXPECT_TRUE(std::isfinite(e.fed_time_s) && e.fed_time_s <= e.time_s) << what;
  }
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end()) << what;
}

TEST(ScreenDecomposed, AgreesWithTheUndividedRunAndRepeatsItself) {
  const Outcome one = run_on(1, 0.15), two = run_on(2, 0.15), again = run_on(2, 0.15),
                three = run_on(3, 0.15);
  expect_exact_balance(one, "1 part");
  expect_exact_balance(two, "2 parts");
  expect_exact_balance(three, "3 parts");
  ASSERT_EQ(two.bounds.size(), 3u);
  ASSERT_EQ(three.bounds.size(), 4u);
  // The edges followed the bed (deep at the feed end): the first moved from the even split towards it.
  EXPECT_LT(two.bounds[1], 0.1) << "edge at " << two.bounds[1];
  // A layout repeats itself bit for bit.
  ASSERT_EQ(two.summary.size(), again.summary.size());
  for (std::size_t k = 0; k < two.summary.size(); ++k) {
    EXPECT_EQ(two.summary[k].undersize_count, again.summary[k].undersize_count);
    EXPECT_EQ(two.summary[k].on_deck_count, again.summary[k].on_deck_count);
  }
  ASSERT_EQ(two.outflow.size(), again.outflow.size());
  for (std::size_t k = 0; k < two.outflow.size(); ++k)
    EXPECT_EQ(two.outflow[k].time_s, again.outflow[k].time_s);
  // The passing of each class agrees with the undivided run within counting noise: the layouts sum
  // forces in another order, so the runs part after a few thousand steps and become two samples of the same
  // process. 4 binomial standard errors of the difference (a class off by more would be a lost or doubled
  // sphere, an attempt state left behind, or a feed drawn differently).
  for (const Outcome* o : {&two, &three})
    for (std::size_t k = 0; k < one.summary.size(); ++k) {
      const auto& a = one.summary[k];
      const auto& b = o->summary[k];
      const double na = static_cast<double>(a.fed_count), nb = static_cast<double>(b.fed_count);
      if (na < 20) continue;  // too few to compare
      const double pa = a.undersize_count / na, pb = b.undersize_count / nb;
      const double se = std::sqrt(std::max(pa * (1 - pa), 0.01) / na + std::max(pb * (1 - pb), 0.01) / nb);
      EXPECT_NEAR(pa, pb, 4 * se) << "class " << a.diameter << " mm";
      EXPECT_NEAR(na, nb, 0.05 * na) << "class " << a.diameter << " mm: the feed rate is the case's";
    }
  // Attempts: every pass closed an attempt on the part where it happened.
  std::int64_t passes_one = 0, passes_two = 0;
  for (const auto& e : one.attempts) passes_one += e.outcome == sift::core::AttemptOutcome::kPass;
  for (const auto& e : two.attempts) passes_two += e.outcome == sift::core::AttemptOutcome::kPass;
  std::int64_t under_two = 0;
  for (const auto& k : two.summary) under_two += k.undersize_count;
  EXPECT_EQ(passes_two, under_two);
  EXPECT_GT(passes_one, 0);
}

TEST(ScreenDecomposed, CheckpointFromTwoPartsResumesOnAnyLayout) {
  // Written at t = 0.1 s on 2 parts while running on to 0.15 s.
  const Outcome at_checkpoint = run_on(2, 0.1);
  const Outcome straight = run_on(2, 0.15, {}, 0.1);
  ASSERT_FALSE(straight.checkpoint.empty());
  for (int parts : {1, 2, 3}) {
    const Outcome resumed = run_on(parts, 0.15, straight.checkpoint);
    expect_exact_balance(resumed, std::to_string(parts) + " parts, resumed", left_of(at_checkpoint));
    std::int64_t fed_a = 0, fed_b = 0;
    for (const auto& k : straight.summary) fed_a += k.fed_count;
    for (const auto& k : resumed.summary) fed_b += k.fed_count;
    EXPECT_NEAR(static_cast<double>(fed_b), static_cast<double>(fed_a), 0.03 * fed_a) << parts << " parts";
    if (parts == 2)  // the layout that wrote it: the same run, bit for bit
      for (std::size_t k = 0; k < straight.summary.size(); ++k) {
        EXPECT_EQ(resumed.summary[k].fed_count, straight.summary[k].fed_count);
        EXPECT_EQ(resumed.summary[k].undersize_count, straight.summary[k].undersize_count);
        EXPECT_EQ(resumed.summary[k].on_deck_count, straight.summary[k].on_deck_count);
      }
  }
}

TEST(ScreenDecomposed, MoreRanksThanTheDeckHoldsIsAnInputError) {
  const auto c = the_case();
  sift::test::ThreadHub hub(40);
  sift::test::ThreadTransport t(hub, 0);
  try {
    sift::dem::ScreenSimulation sim(c, 1, 1, &t);
    FAIL() << "40 slabs on a 200 mm deck accepted";
  } catch (const sift::core::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ranks"), std::string::npos) << what;
    EXPECT_NE(what.find("at most"), std::string::npos) << what;
  }
}

}  // namespace
