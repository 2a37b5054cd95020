// What the fuzzers found in core's parsers (docs/testing.md, "Fuzzing"), one test each: a case file, a
// measured-data CSV and a run file whose values are out of range are each an InputError naming the field
// (for a run file: the path, the dataset or attribute, the row and the column), never a crash, an
// out-of-bounds write, a huge allocation or a silently wrong statistic.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "../common/case_toml.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/case.hpp"
#include "sift/io/measured_csv.hpp"
#include "sift/io/run_file.hpp"
#include "sift/stats/attempt_stats.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sift::core;

InputError error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return {"", "", ""};
}

const std::string kDeck = sift::test::kBaseDeckToml + sift::test::kReferenceVibrationToml;

std::string material(const std::string& density) {
  return "[material]\ndensity_kg_m3 = " + density +
         "\nyoung_pa = 1e7\npoisson = 0.29\nsliding_friction = 0.3\nrolling_friction = 0.002\n"
         "damping_s = 1e-5\n[deck_contact]\nsliding_friction = 0.3\nrolling_friction = 0.002\n"
         "damping_s = 1e-5\n";
}

std::string feed(const std::string& diameters, const std::string& fractions) {
  return "[feed]\nrate_kg_s = 0.1\ndiameters_mm = " + diameters + "\nmass_fractions = " + fractions + "\n";
}

const std::string kRun = "[run]\nend_time_s = 2.0\nsteady_from_s = 0.5\nsegments = 4\n";

std::string good_case() {
  return kDeck + material("2500") + feed("[1.5, 2.0, 3.0]", "[0.3, 0.3, 0.4]") + kRun;
}

}  // namespace

TEST(CaseInput, AnEmptyKeyIsNamed) {
  EXPECT_NO_THROW(parse_case(good_case()));
  const InputError root = error_of([] { parse_case("\"\" = 1\n" + good_case()); });
  EXPECT_NE(root.field().find("\"\""), std::string::npos) << root.what();
  const InputError in_run = error_of([] { parse_case(good_case() + "\"\" = 1\n"); });
  EXPECT_EQ(in_run.field(), "run.\"\"") << in_run.what();
}

TEST(CaseInput, ANonAsciiCharacterOutsideStringsIsASyntaxError) {
  // toml++ 3.3.0 reached __builtin_unreachable on U+00D4 in a bare key (its Unicode whitespace table).
  const InputError e = error_of([] { parse_case(good_case() + "l\xC3\x94ngth = 1\n", "case.toml"); });
  const std::string good = good_case();
  const auto line = std::count(good.begin(), good.end(), '\n') + 1;
  EXPECT_EQ(e.field(), "case.toml:" + std::to_string(line) + ":2");
  EXPECT_NE(e.allowed().find("ASCII"), std::string::npos) << e.what();
  // toml++ also tests the character after a backslash (and whitespace) for whitespace.
  const InputError escape =
      error_of([] { parse_case("[deck]\nname = \"\"\"a\\\n\xC3\x94\"\"\"\n", "case.toml"); });
  EXPECT_EQ(escape.field(), "case.toml:2:12");
  // In comments and strings it is fine.
  const std::string named = "# \xC3\x94 in a comment\n" + kDeck.substr(0, 7) +
                            "name = \"\xC3\x94 '\\\" \"\n" + kDeck.substr(7) + material("2500") +
                            feed("[1.5, 2.0, 3.0]", "[0.3, 0.3, 0.4]") + kRun;
  EXPECT_EQ(parse_case(named).design.name, "\xC3\x94 '\" ");
}

TEST(CaseInput, ADiameterThatIsZeroInMetresIsRefused) {
  // 5e-324 mm is > 0, but 0 in m: it gave a sphere of no mass and a time step of 0.
  const InputError e =
      error_of([] { parse_case(kDeck + material("2500") + feed("[5e-324]", "[1.0]") + kRun); });
  EXPECT_EQ(e.field(), "feed.diameters_mm[0]");
  // 1e-306 mm is a normal double, 1e-309 m is not.
  const InputError same = error_of([] {
    parse_case(kDeck + material("2500") + feed("[1e-306, 1.0000000000000002e-306]", "[0.5, 0.5]") + kRun);
  });
  EXPECT_EQ(same.field().rfind("feed.diameters_mm[", 0), 0u) << same.what();
}

TEST(CaseInput, ADensityThatGivesNoTimeStepNamesTheTimeStep) {
  const InputError e = error_of(
      [] { parse_case(kDeck + material("5e-324") + feed("[1.5, 2.0, 3.0]", "[0.3, 0.3, 0.4]") + kRun); });
  EXPECT_EQ(e.field(), "run.time_step_s");
  EXPECT_NE(e.allowed().find("material.density_kg_m3"), std::string::npos) << e.what();
}

TEST(MeasuredCsvInput, ADeckShorterThanTheDefaultFeedZoneIsRefused) {
  const std::string header =
      "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,passed\n";
  EXPECT_NO_THROW(parse_measured_csv(header + "sq,3.5,3.5,3.0,3.0,50,2.0,,1000,900\n", "lab.csv"));
  const InputError e =
      error_of([&] { parse_measured_csv(header + "sq,3.5,3.5,3.0,3.0,40,2.0,,1000,900\n", "lab.csv"); });
  EXPECT_EQ(e.field().rfind("lab.csv:2:length_mm", 0), 0u) << e.what();
  EXPECT_EQ(e.value(), "40");
  // With a zone that fits, the short deck is fine.
  EXPECT_NO_THROW(parse_measured_csv(
      "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,zone_length_mm,diameter_mm,segment,fed,"
      "passed\nsq,3.5,3.5,3.0,3.0,40,20,2.0,,1000,900\n",
      "lab.csv"));
}

namespace {

// A small consistent run file, and edits of its stored values through the HDF5 API (the file's
// structure stays valid; only values change, as a damaged or hand-edited file would have them).
class RunFileInput : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("sift_run_input_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "run.h5").string();
    write_run();
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write_run() {
    const Case c = parse_case(good_case());
    std::vector<FeedEvent> fed;
    std::vector<AttemptEvent> att;
    std::vector<OutflowEvent> out;
    std::vector<ClassSummary> sum(c.feed.classes.size());
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k].diameter = c.feed.classes[k].diameter;
    for (std::uint64_t i = 0; i < 30; ++i) {
      const auto cls = static_cast<std::int32_t>(i % 3);
      const double t0 = 0.05 * static_cast<double>(i), mass = 1e-5 * (1 + cls);
      fed.push_back({t0, i, cls, 0.01, mass});
      AttemptEvent a;
      a.time_s = t0 + 0.01;
      a.particle = i;
      a.size_class = cls;
      a.y = 0.1;
      a.normal_speed = 0.1;
      a.attempt_number = 1;
      a.outcome = cls < 2 ? AttemptOutcome::kPass : AttemptOutcome::kFailure;
      a.kind = AttemptKind::kLanding;
      att.push_back(a);
      OutflowEvent o;
      o.time_s = t0 + 0.02;
      o.particle = i;
      o.size_class = cls;
      o.y = cls < 2 ? 0.1 : 0.6;
      o.mass_kg = mass;
      o.fed_time_s = t0;
      o.attempts = 1;
      o.kind = cls < 2 ? OutflowKind::kUndersize : OutflowKind::kOversize;
      out.push_back(o);
      auto& s = sum[static_cast<std::size_t>(cls)];
      ++s.fed_count;
      s.fed_mass_kg += mass;
      (cls < 2 ? s.undersize_count : s.oversize_count) += 1;
      (cls < 2 ? s.undersize_mass_kg : s.oversize_mass_kg) += mass;
    }
    RunFileWriter w(path_, c, 1, c.run.time_step_s);
    w.append(std::span<const FeedEvent>(fed));
    w.append(std::span<const AttemptEvent>(att));
    w.append(std::span<const OutflowEvent>(out));
    w.write_summary(sum);
    w.finish();
  }

  // The attempts table rewritten as sift wrote it before 2026-12-25: the same members but "kind".
  void strip_attempt_kind() {
    const std::vector<AttemptEvent> rows = read_attempt_events(path_);
    const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "/events/attempts", H5P_DEFAULT), 0);
    const hid_t outcome = H5Tenum_create(H5T_NATIVE_UINT8);
    const std::uint8_t values[3] = {0, 1, 2};
    H5Tenum_insert(outcome, "failure", &values[0]);
    H5Tenum_insert(outcome, "pass", &values[1]);
    H5Tenum_insert(outcome, "open", &values[2]);
    using E = AttemptEvent;
    const hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(E));
    H5Tinsert(t, "time_s", offsetof(E, time_s), H5T_NATIVE_DOUBLE);
    H5Tinsert(t, "particle", offsetof(E, particle), H5T_NATIVE_UINT64);
    H5Tinsert(t, "size_class", offsetof(E, size_class), H5T_NATIVE_INT32);
    H5Tinsert(t, "x", offsetof(E, x), H5T_NATIVE_DOUBLE);
    H5Tinsert(t, "y", offsetof(E, y), H5T_NATIVE_DOUBLE);
    H5Tinsert(t, "z", offsetof(E, z), H5T_NATIVE_DOUBLE);
    H5Tinsert(t, "normal_speed", offsetof(E, normal_speed), H5T_NATIVE_DOUBLE);
    H5Tinsert(t, "tangential_speed", offsetof(E, tangential_speed), H5T_NATIVE_DOUBLE);
    H5Tinsert(t, "attempt_number", offsetof(E, attempt_number), H5T_NATIVE_INT32);
    H5Tinsert(t, "outcome", offsetof(E, outcome), outcome);
    const hsize_t n = rows.size();
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t d = H5Dcreate2(f, "/events/attempts", t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    ASSERT_GE(H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), 0);
    H5Dclose(d);
    H5Sclose(space);
    H5Tclose(t);
    H5Tclose(outcome);
    H5Fclose(f);
  }

  // Member `column` of row `row` of table `table` set to `value` (T: double, int32 or int64).
  template <class T>
  void set_field(const char* table, const char* column, hsize_t row, T value) {
    const hid_t mem = std::is_same_v<T, double>         ? H5T_NATIVE_DOUBLE
                      : std::is_same_v<T, std::int32_t> ? H5T_NATIVE_INT32
                                                        : H5T_NATIVE_INT64;
    const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t d = H5Dopen2(f, table, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    const hid_t type = H5Tcreate(H5T_COMPOUND, sizeof(T));
    H5Tinsert(type, column, 0, mem);
    const hid_t space = H5Dget_space(d);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space, &n, nullptr);
    std::vector<T> v(n);
    ASSERT_GE(H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    v.at(row) = value;
    ASSERT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    H5Sclose(space);
    H5Tclose(type);
    H5Dclose(d);
    H5Fclose(f);
  }

  template <class T>
  void set_parameter(const char* name, T value) {
    const hid_t mem = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
    const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t g = H5Gopen2(f, "/parameters", H5P_DEFAULT);
    const hid_t a = H5Aopen(g, name, H5P_DEFAULT);
    ASSERT_GE(a, 0);
    ASSERT_GE(H5Awrite(a, mem, &value), 0);
    H5Aclose(a);
    H5Gclose(g);
    H5Fclose(f);
  }

  InputError read_error() {
    return error_of([&] { read_run(path_); });
  }

  fs::path dir_;
  std::string path_;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST_F(RunFileInput, TheUnchangedFileReads) {
  const RunData r = read_run(path_);
  EXPECT_EQ(r.passing.classes.size(), 3u);
  EXPECT_EQ(r.mass_balance_error_kg, 0.0);
}

TEST_F(RunFileInput, AttemptKindsReadBackAndAnOlderFileReadsThemAsUnknown) {
  // write_run()'s attempts are all landings: the landing statistics are the class's own.
  const RunData r = read_run(path_);
  ASSERT_EQ(r.attempts.size(), 3u);
  const AttemptClassStats& a = r.attempts[0];
  ASSERT_GT(a.attempts, 0);
  EXPECT_EQ(a.landing.attempts, a.attempts);
  EXPECT_EQ(a.landing.passes, a.passes);
  EXPECT_EQ(a.crossing.attempts, 0);
  EXPECT_EQ(a.landing.p, a.p_single_attempt);
  EXPECT_EQ(a.landing.per_m, a.attempts_per_m);
  EXPECT_EQ(a.crossing.per_m, 0.0);
  // A file written before the kinds were recorded still reads, with no kind: no statistics by kind, the
  // class's own unchanged.
  strip_attempt_kind();
  for (const AttemptEvent& e : read_attempt_events(path_)) EXPECT_EQ(e.kind, AttemptKind::kUnknown);
  const RunData old = read_run(path_);
  EXPECT_EQ(old.attempts[0].attempts, a.attempts);
  EXPECT_EQ(old.attempts[0].p_single_attempt, a.p_single_attempt);
  EXPECT_EQ(old.attempts[0].landing.attempts, 0);
  EXPECT_TRUE(std::isnan(old.attempts[0].landing.p));
  EXPECT_TRUE(std::isnan(old.attempts[0].crossing.per_m));
}

TEST_F(RunFileInput, ANaNOutflowPositionIsNamed) {
  // It was clamped (NaN stays NaN) and cast to a segment index: a write out of bounds.
  set_field("/events/outflow", "y", 3, kNaN);
  const InputError e = read_error();
  EXPECT_EQ(e.field(), path_ + ":/events/outflow[3].y");
  EXPECT_EQ(e.value(), "nan");
}

TEST_F(RunFileInput, AHugeAttemptCountIsNamed) {
  // 2^31 - 1 attempts to pass sized a histogram of 16 GB.
  set_field<std::int32_t>("/events/outflow", "attempts", 0, 0x7fffffff);
  const InputError e = read_error();
  EXPECT_EQ(e.field(), path_ + ":/events/outflow[0].attempts");
  EXPECT_EQ(e.value(), "2147483647");
}

TEST_F(RunFileInput, NegativeMassesAndNonFiniteTimesAreNamed) {
  set_field("/events/feed", "mass_kg", 2, -1.0);
  EXPECT_EQ(read_error().field(), path_ + ":/events/feed[2].mass_kg");
  write_run();
  set_field("/events/attempts", "time_s", 5, kInf);
  EXPECT_EQ(read_error().field(), path_ + ":/events/attempts[5].time_s");
  write_run();
  set_field("/events/outflow", "fed_time_s", 1, 10.0);  // fed after it left
  EXPECT_EQ(read_error().field(), path_ + ":/events/outflow[1].fed_time_s");
  write_run();
  set_field("/summary", "oversize_mass_kg", 2, -1e-5);
  EXPECT_EQ(read_error().field(), path_ + ":/summary[2].oversize_mass_kg");
}

TEST_F(RunFileInput, SummaryCountsNearInt64OverflowAreNamed) {
  // fed - undersize - oversize - on deck overflowed int64 (undefined behaviour).
  set_field<std::int64_t>("/summary", "undersize_count", 0, std::numeric_limits<std::int64_t>::min() + 1);
  EXPECT_EQ(read_error().field(), path_ + ":/summary[0].undersize_count");
  write_run();
  set_field<std::int64_t>("/summary", "fed_count", 1, std::numeric_limits<std::int64_t>::max());
  const InputError e = read_error();
  EXPECT_EQ(e.field(), path_ + ":/summary[1].fed_count");
  EXPECT_NE(e.allowed().find("9007199254740992"), std::string::npos) << e.what();
}

TEST_F(RunFileInput, ParametersAreCheckedBeforeUse) {
  set_parameter("time_step_s", kNaN);
  EXPECT_EQ(read_error().field(), path_ + ":/parameters@time_step_s");
  write_run();
  set_parameter("time_step_s", 1.0);  // far above the case's stability limit
  EXPECT_EQ(read_error().field(), path_ + ":/parameters@time_step_s");
  write_run();
  set_parameter("end_time_s", kInf);
  EXPECT_EQ(read_error().field(), path_ + ":/parameters@end_time_s");
  write_run();
  set_parameter("steady_from_s", -1.0);
  EXPECT_EQ(read_error().field(), path_ + ":/parameters@steady_from_s");
  write_run();
  // A short window of a case (`sift simulate --end-time` before its steady_from_s) is a valid run: it
  // reads, and is analysed with a steady window given on the command line.
  set_parameter("steady_from_s", 5.0);  // end_time_s = 2.0
  EXPECT_NO_THROW(read_run(path_));
  EXPECT_EQ(read_run(path_, 0.0).config.run.steady_from_s, 0.0);
  write_run();
  // 2^32 was cast to int (0 segments): now refused before the cast.
  set_parameter<std::int64_t>("segments", std::int64_t{1} << 32);
  const InputError e = read_error();
  EXPECT_EQ(e.field(), path_ + ":/parameters@segments");
  EXPECT_EQ(e.value(), "4294967296");
}

TEST(AttemptStatsInput, EventRowsThatWouldIndexOutOfBoundsAreRefused) {
  const std::vector<double> diameters = {1e-3};
  ScreenDesign design;
  design.length = 0.6;
  OutflowEvent o;
  o.time_s = 1;
  o.y = kNaN;
  o.mass_kg = 1e-5;
  o.attempts = 1;
  const InputError y = error_of([&] { compute_passing(design, diameters, std::span(&o, 1), {}, 0, 4); });
  EXPECT_EQ(y.field(), "events/outflow y");
  o.y = 0.1;
  o.attempts = 0x7fffffff;
  const InputError k = error_of([&] { compute_attempt_stats(diameters, {}, std::span(&o, 1), {}, 0); });
  EXPECT_EQ(k.field(), "events/outflow attempts");
}
