// Case files: valid cases load with SI values; every kind of bad input is an InputError that names the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "../common/case_toml.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/case.hpp"

namespace {

const std::string kValid = R"(
[deck]
aperture_x_mm = 3.5
aperture_y_mm = 3.5
bar_x_mm = 3.0
bar_y_mm = 3.0
length_mm = 600
width_mm = 65
thickness_mm = 1.0
incline_deg = 15
)" + sift::test::kReferencePhysicsToml +
                           R"([feed]
rate_kg_s = 0.1
diameters_mm = [1.5, 2.0, 3.0]
mass_fractions = [0.3, 0.3, 0.4]
[run]
end_time_s = 1.0
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

sift::core::InputError error_of(const std::string& text) {
  try {
    sift::core::parse_case(text);
  } catch (const sift::core::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return {"", "", ""};
}

TEST(CaseLoader, ValidCaseLoadsInSi) {
  const auto c = sift::core::parse_case(kValid);
  EXPECT_DOUBLE_EQ(c.design.aperture_x, 3.5e-3);
  EXPECT_DOUBLE_EQ(c.design.width, 0.065);
  EXPECT_NEAR(c.design.open_area(), 3.5 * 3.5 / (6.5 * 6.5), 1e-12);
  ASSERT_EQ(c.feed.classes.size(), 3u);
  EXPECT_DOUBLE_EQ(c.feed.classes[2].diameter, 3.0e-3);
  EXPECT_GT(c.run.time_step_s, 0.0);  // automatic time step filled in
}

TEST(CaseLoader, UnknownKeyIsNamed) {
  const auto e = error_of(replace(kValid, "incline_deg = 15", "incline_deg = 15\nincline_dge = 3"));
  EXPECT_EQ(e.field(), "deck.incline_dge");
}

TEST(CaseLoader, MissingKeyIsNamed) {
  const auto e = error_of(replace(kValid, "bar_y_mm = 3.0\n", ""));
  EXPECT_EQ(e.field(), "deck.bar_y_mm");
  EXPECT_EQ(e.value(), "(missing)");
}

TEST(CaseLoader, WrongTypeIsNamed) {
  const auto e = error_of(replace(kValid, "frequency_hz = 20", "frequency_hz = \"fast\""));
  EXPECT_EQ(e.field(), "vibration.frequency_hz");
}

TEST(CaseLoader, OutOfRangeValuesNameTheRange) {
  auto e = error_of(replace(kValid, "aperture_x_mm = 3.5", "aperture_x_mm = -1"));
  EXPECT_EQ(e.field(), "deck.aperture_x_mm");
  EXPECT_EQ(e.value(), "-1");
  EXPECT_NE(e.allowed().find("(0"), std::string::npos);
  e = error_of(replace(kValid, "poisson = 0.29", "poisson = 0.5"));
  EXPECT_EQ(e.field(), "material.poisson");
  EXPECT_EQ(e.allowed(), "[0, 0.5)");
  e = error_of(replace(kValid, "bar_x_mm = 3.0", "bar_x_mm = 0"));
  EXPECT_EQ(e.field(), "deck.bar_x_mm");
}

// run.stop_when_ci_pp has no default: absent, the rule is off (the run goes to its end time).
TEST(CaseLoader, StopRuleIsOffUnlessGivenAndHeldToItsRange) {
  EXPECT_FALSE(sift::core::parse_case(kValid).run.stop.on());
  const auto c =
      sift::core::parse_case(replace(kValid, "end_time_s = 1.0", "end_time_s = 1.0\nstop_when_ci_pp = 2"));
  EXPECT_TRUE(c.run.stop.on());
  EXPECT_EQ(c.run.stop.ci_half_width_pp, 2.0);
  EXPECT_NE(c, sift::core::parse_case(kValid));
  EXPECT_EQ(
      sift::core::parse_case(replace(kValid, "end_time_s = 1.0", "end_time_s = 1.0\nstop_when_ci_pp = 50"))
          .run.stop.ci_half_width_pp,
      50.0);
  for (const char* bad : {"0", "50.0001", "-2"}) {
    const auto e = error_of(
        replace(kValid, "end_time_s = 1.0", std::string("end_time_s = 1.0\nstop_when_ci_pp = ") + bad));
    EXPECT_EQ(e.field(), "run.stop_when_ci_pp") << bad;
    EXPECT_NE(e.allowed().find("(0, 50]"), std::string::npos) << e.allowed();
  }
}

TEST(CaseLoader, WidthMustBeWholePitches) {
  const auto e = error_of(replace(kValid, "width_mm = 65", "width_mm = 66"));
  EXPECT_EQ(e.field(), "deck.width_mm");
  EXPECT_NE(e.allowed().find("6.5"), std::string::npos);
}

TEST(CaseLoader, TimeStepAboveStabilityLimitIsRejectedWithBothNumbers) {
  const auto e = error_of(replace(kValid, "end_time_s = 1.0", "end_time_s = 1.0\ntime_step_s = 1e-3"));
  EXPECT_EQ(e.field(), "run.time_step_s");
  EXPECT_NE(e.allowed().find("stability limit"), std::string::npos);
}

TEST(CaseLoader, FractionsMustSumToOneAndMatchDiameters) {
  auto e = error_of(replace(kValid, "[0.3, 0.3, 0.4]", "[0.3, 0.3, 0.3]"));
  EXPECT_EQ(e.field(), "feed.mass_fractions");
  e = error_of(replace(kValid, "[0.3, 0.3, 0.4]", "[0.5, 0.5]"));
  EXPECT_EQ(e.field(), "feed.mass_fractions");
}

TEST(CaseLoader, SyntaxErrorGivesLocation) {
  const auto e = error_of("[deck\naperture_x_mm = 3");
  EXPECT_NE(e.field().find("<string>:"), std::string::npos);
}

TEST(CaseLoader, FuzzedInputsNeverCrash) {
  // Deterministic mutations of a valid file: every outcome must be a parsed case or an InputError.
  std::uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return state >> 33;
  };
  const std::string alphabet = "[]=\"#.,-+e0123456789 \nabc_xyz";
  for (int trial = 0; trial < 2000; ++trial) {
    std::string s = kValid;
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int k = 0; k < edits; ++k) {
      const size_t pos = next() % s.size();
      switch (next() % 3) {
        case 0:
          s[pos] = alphabet[next() % alphabet.size()];
          break;
        case 1:
          s.erase(pos, 1 + next() % 8);
          break;
        default:
          s.insert(pos, 1, alphabet[next() % alphabet.size()]);
          break;
      }
    }
    try {
      sift::core::parse_case(s);
    } catch (const sift::core::InputError&) {
    }
  }
  SUCCEED();
}

}  // namespace

// Every case shipped in data/cases loads (a broken one would only show when a user runs it), and the
// industrial section is the size its comments state: 1.3 m x 2.4 m, 9.1 kg/s.
TEST(CaseLoader, ShippedCasesLoad) {
  const std::filesystem::path dir = std::filesystem::path(SIFT_SOURCE_DIR) / "data" / "cases";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(sift::core::load_case(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 10);
  const auto c = sift::core::load_case((dir / "industrial.toml").string());
  EXPECT_DOUBLE_EQ(c.design.width, 1.3);
  EXPECT_DOUBLE_EQ(c.design.length, 2.4);
  EXPECT_DOUBLE_EQ(c.feed.mass_rate_kg_s, 9.1);
}
