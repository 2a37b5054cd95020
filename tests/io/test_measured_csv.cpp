// Measured passings from CSV: a valid file becomes designs with counts; every malformed entry is an
// InputError naming the line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sift/core/case_schema.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/measured_csv.hpp"

using sift::core::InputError;
using sift::core::parse_measured_csv;

namespace {

const std::string kHeader =
    "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,passed\n";

InputError error_of(const std::string& text) {
  try {
    parse_measured_csv(text, "lab.csv");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return {"", "", ""};
}

}  // namespace

TEST(MeasuredCsv, OverallAndSegmentRows) {
  const std::string text = kHeader +
                           "# lab series, 2024\n"
                           "sq,3.5,3.5,3.0,3.0,600,2.0,,1000,900\n"
                           "sq,3.5,3.5,3.0,3.0,600,1.0,,500,500\n"
                           "\n"
                           "slot,3.5,7,3.0,6.0,600,2.0,1,800,500\r\n"
                           "slot,3.5,7,3.0,6.0,600,2.0,3,800,100\n"
                           "slot,3.5,7,3.0,6.0,600,2.0,,800,600\n";
  const auto designs = parse_measured_csv(text, "lab.csv");
  ASSERT_EQ(designs.size(), 2u);
  const auto& sq = designs[0];
  EXPECT_EQ(sq.design.name, "sq");
  EXPECT_DOUBLE_EQ(sq.design.aperture_x, 3.5e-3);
  EXPECT_EQ(sq.segments, 0);
  ASSERT_EQ(sq.passing.classes.size(), 2u);
  EXPECT_DOUBLE_EQ(sq.passing.classes[0].diameter, 1.0e-3);  // sorted by diameter
  EXPECT_DOUBLE_EQ(sq.passing.classes[1].fed_count, 1000);
  EXPECT_DOUBLE_EQ(sq.passing.classes[1].fraction_passing, 0.9);
  // Feed mass fractions of spheres: 500 x 1^3 : 1000 x 2^3 = 500 : 8000.
  EXPECT_NEAR(sq.feed.classes[0].mass_fraction, 500.0 / 8500.0, 1e-15);
  const auto& slot = designs[1];
  EXPECT_EQ(slot.segments, 3);
  ASSERT_EQ(slot.passing.classes.size(), 1u);
  const auto& c = slot.passing.classes[0];
  ASSERT_EQ(c.along_deck_fraction.size(), 3u);
  EXPECT_DOUBLE_EQ(c.along_deck_fraction[0], 500.0 / 800.0);
  EXPECT_DOUBLE_EQ(c.along_deck_fraction[1], 0.0);  // a segment without a row passed nothing
  EXPECT_DOUBLE_EQ(c.along_deck_fraction[2], 100.0 / 800.0);
  EXPECT_DOUBLE_EQ(c.passed_count, 600);
}

TEST(MeasuredCsv, HeaderErrorsNameTheColumn) {
  auto e = error_of(
      "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y,length_mm,diameter_mm,segment,fed,passed\n");
  EXPECT_NE(e.field().find("lab.csv:1"), std::string::npos) << e.field();
  EXPECT_NE(e.field().find("column 5"), std::string::npos) << e.field();
  EXPECT_EQ(e.value(), "bar_y");
  e = error_of("");
  EXPECT_EQ(e.value(), "(no header)");
}

TEST(MeasuredCsv, BadNumbersNameLineAndColumn) {
  auto e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,1000,900\nsq,3.5,3.5,3.0,3.0,600,abc,,1000,900\n");
  EXPECT_EQ(e.field(), "lab.csv:3:diameter_mm (column 7)");
  e = error_of(kHeader + "sq,3.5,-3.5,3.0,3.0,600,2.0,,1000,900\n");
  EXPECT_EQ(e.field(), "lab.csv:2:aperture_y_mm (column 3)");
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,-1,0\n");
  EXPECT_EQ(e.field(), "lab.csv:2:fed (column 9)");
  EXPECT_EQ(e.value(), "-1");
  EXPECT_EQ(e.allowed(), "[0, 1e+15]");
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,100,101\n");
  EXPECT_EQ(e.field(), "lab.csv:2:passed (column 10)");
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,0,100,10\n");
  EXPECT_EQ(e.field(), "lab.csv:2:segment (column 8)");
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,100\n");
  EXPECT_EQ(e.field(), "lab.csv:2");
  e = error_of(kHeader + ",3.5,3.5,3.0,3.0,600,2.0,,100,10\n");
  EXPECT_EQ(e.field(), "lab.csv:2:design (column 1)");
}

TEST(MeasuredCsv, InconsistentRowsAreErrors) {
  // The same design with another geometry.
  auto e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,100,10\nsq,3.5,3.5,3.0,3.0,700,1.0,,100,90\n");
  EXPECT_EQ(e.field(), "lab.csv:3:length_mm (column 6)");
  // Two overall rows for one class.
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,100,10\nsq,3.5,3.5,3.0,3.0,600,2.0,,100,20\n");
  EXPECT_EQ(e.field(), "lab.csv:3:segment (column 8)");
  // Segments that pass more than was fed.
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,1,100,60\nsq,3.5,3.5,3.0,3.0,600,2.0,2,100,60\n");
  EXPECT_NE(e.field().find("passed"), std::string::npos);
  // Overall passed disagreeing with its segments.
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,1,100,60\nsq,3.5,3.5,3.0,3.0,600,2.0,,100,70\n");
  EXPECT_NE(e.field().find("passed"), std::string::npos);
  EXPECT_EQ(e.value(), "70");
  EXPECT_EQ(e.field(), "lab.csv:3:passed (column 10)");
  // Another fed count on a segment row of the same class.
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,1,100,60\nsq,3.5,3.5,3.0,3.0,600,2.0,2,90,10\n");
  EXPECT_EQ(e.field(), "lab.csv:3:fed (column 9)");
}

TEST(MeasuredCsv, TheOriginalTenColumnsKeepEveryDefault) {
  // An original-format file: geometry and counts only, all else at the documented defaults.
  const auto designs = parse_measured_csv(kHeader +
                                              "sq,3.5,3.5,3.0,3.0,600,2.0,,1000,900\n"
                                              "sq,3.5,3.5,3.0,3.0,600,1.0,,500,500\n",
                                          "lab.csv");
  ASSERT_EQ(designs.size(), 1u);
  const auto& m = designs[0];
  const sift::core::ScreenDesign defaults;
  const sift::core::Feed feed_defaults;
  EXPECT_EQ(m.design.width, defaults.width);
  EXPECT_EQ(m.design.thickness, defaults.thickness);
  EXPECT_EQ(m.design.incline_rad, defaults.incline_rad);
  EXPECT_EQ(m.design.amplitude, defaults.amplitude);
  EXPECT_EQ(m.design.frequency_hz, defaults.frequency_hz);
  EXPECT_EQ(m.design.vibration_angle_rad, defaults.vibration_angle_rad);
  EXPECT_EQ(m.feed.mass_rate_kg_s, 0.0);
  EXPECT_EQ(m.feed.zone_start, 0.0);
  EXPECT_EQ(m.feed.zone_length, feed_defaults.zone_length);
  EXPECT_EQ(m.feed.zone_length, 0.05);
  for (const auto& c : m.passing.classes) {
    EXPECT_EQ(c.leaving_count, 0.0);
    EXPECT_EQ(c.dispersion, 1.0);
    EXPECT_EQ(sift::core::binomial_trials(c), c.fed_count);
  }
  EXPECT_NEAR(m.feed.classes[1].mass_fraction, 8000.0 / 8500.0, 1e-15);
}

TEST(MeasuredCsv, OptionalColumnsByNameInAnyOrder) {
  // Optional columns interleaved with the required ones, the required ones out of their usual order.
  const std::string text =
      "design,dispersion,diameter_mm,zone_length_mm,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,"
      "length_mm,segment,width_mm,thickness_mm,incline_deg,amplitude_mm,frequency_hz,vibration_angle_deg,"
      "feed_rate_kg_s,zone_start_mm,mass_fraction,leaving,fed,passed\n"
      "sq,2.5,2.0,60,3.5,3.5,3,3,600,,65,1.5,12,1.2,25,45,0.15,10,0.75,950.5,1000,500.25\n"
      "sq,2.5,2.0,60,3.5,3.5,3,3,600,1,65,1.5,12,1.2,25,45,0.15,10,0.75,950.5,1000,400.25\n"
      "sq,2.5,2.0,60,3.5,3.5,3,3,600,2,65,1.5,12,1.2,25,45,0.15,10,0.75,950.5,1000,100\n"
      "sq,,4.0,60,3.5,3.5,3,3,600,,65,1.5,12,1.2,25,45,0.15,10,0.25,,200.5,0\n"
      "sq,,4.0,60,3.5,3.5,3,3,600,2,65,1.5,12,1.2,25,45,0.15,10,0.25,,200.5,0\n";
  const auto designs = parse_measured_csv(text, "lab.csv");
  ASSERT_EQ(designs.size(), 1u);
  const auto& m = designs[0];
  EXPECT_DOUBLE_EQ(m.design.width, 0.065);
  EXPECT_DOUBLE_EQ(m.design.thickness, 1.5e-3);
  EXPECT_NEAR(m.design.incline_rad, 12 * M_PI / 180, 1e-15);
  EXPECT_DOUBLE_EQ(m.design.amplitude, 1.2e-3);
  EXPECT_DOUBLE_EQ(m.design.frequency_hz, 25);
  EXPECT_NEAR(m.design.vibration_angle_rad, M_PI / 4, 1e-15);
  EXPECT_DOUBLE_EQ(m.feed.mass_rate_kg_s, 0.15);
  EXPECT_DOUBLE_EQ(m.feed.zone_start, 0.010);
  EXPECT_DOUBLE_EQ(m.feed.zone_length, 0.060);
  EXPECT_EQ(m.segments, 2);
  ASSERT_EQ(m.feed.classes.size(), 2u);
  EXPECT_DOUBLE_EQ(m.feed.classes[0].mass_fraction, 0.75);  // given, not inferred from the counts
  const auto& c = m.passing.classes[0];
  EXPECT_DOUBLE_EQ(c.fed_count, 1000);
  EXPECT_DOUBLE_EQ(c.leaving_count, 950.5);
  EXPECT_DOUBLE_EQ(c.dispersion, 2.5);
  EXPECT_DOUBLE_EQ(c.passed_count, 500.25);
  // The trials are the leaving particles: the passing and its segments are shares of them.
  EXPECT_DOUBLE_EQ(c.fraction_passing, 500.25 / 950.5);
  EXPECT_DOUBLE_EQ(c.along_deck_fraction[0], 400.25 / 950.5);
  EXPECT_DOUBLE_EQ(c.along_deck_fraction[1], 100 / 950.5);
  const auto& coarse = m.passing.classes[1];
  EXPECT_DOUBLE_EQ(coarse.fed_count, 200.5);  // fractional counts are accepted
  EXPECT_EQ(coarse.leaving_count, 0.0);
  EXPECT_EQ(coarse.dispersion, 1.0);
  EXPECT_EQ(coarse.along_deck_fraction, (std::vector<double>{0.0, 0.0}));
}

TEST(MeasuredCsv, HeaderColumnsAreCheckedByName) {
  // Unknown: named, with the list of allowed columns.
  auto e = error_of(
      "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,"
      "passed,widht_mm\n");
  EXPECT_EQ(e.field(), "lab.csv:1: header column 11");
  EXPECT_EQ(e.value(), "widht_mm");
  EXPECT_NE(e.allowed().find("width_mm"), std::string::npos) << e.allowed();
  EXPECT_NE(e.allowed().find("dispersion"), std::string::npos) << e.allowed();
  // Twice.
  e = error_of(
      "design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,segment,fed,"
      "passed,fed\n");
  EXPECT_EQ(e.field(), "lab.csv:1: header column 11");
  EXPECT_NE(e.allowed().find("column 9"), std::string::npos) << e.allowed();
  // A required column missing.
  e = error_of("design,aperture_x_mm,aperture_y_mm,bar_x_mm,bar_y_mm,length_mm,diameter_mm,fed,passed\n");
  EXPECT_EQ(e.field(), "lab.csv:1: header");
  EXPECT_EQ(e.value(), "(no column segment)");
  // Rows hold as many fields as the header.
  e = error_of(kHeader.substr(0, kHeader.size() - 1) + ",width_mm\nsq,3.5,3.5,3.0,3.0,600,2.0,,100,10\n");
  EXPECT_EQ(e.field(), "lab.csv:2");
}

TEST(MeasuredCsv, BadOptionalValuesNameLineColumnValueAndRange) {
  const std::string head = kHeader.substr(0, kHeader.size() - 1);
  const std::string row = "sq,3.5,3.5,3.0,3.0,600,2.0,,100,10,";
  struct Case {
    std::string column, value, allowed;
  };
  for (const Case& c : std::vector<Case>{{"width_mm", "0", "(0, 100000]"},
                                         {"thickness_mm", "abc", "a number in (0, 100]"},
                                         {"incline_deg", "50", "[-45, 45]"},
                                         {"amplitude_mm", "-1", "[0, 100]"},
                                         {"frequency_hz", "1e4", "[0, 1000]"},
                                         {"vibration_angle_deg", "181", "[0, 180]"},
                                         {"feed_rate_kg_s", "nan", "a number in [0, 1000]"},
                                         {"zone_length_mm", "0", "(0, 100000]"},
                                         {"mass_fraction", "1.5", "[0, 1]"},
                                         {"leaving", "0", "(0, 1e+15]"},
                                         {"dispersion", "0.5", "[1, 1000000]"}}) {
    const auto e = error_of(head + "," + c.column + "\n" + row + c.value + "\n");
    EXPECT_EQ(e.field(), "lab.csv:2:" + c.column + " (column 11)") << c.column;
    EXPECT_EQ(e.value(), c.value == "abc" || c.value == "nan" ? '"' + c.value + '"' : c.value) << c.column;
    EXPECT_EQ(e.allowed(), c.allowed) << c.column;
  }
  // A design column holds what the case file's key of the same name may hold (one range for both,
  // core/case_schema.hpp): an aperture of 2 m is refused here as in a case file.
  const auto big = error_of(kHeader + "sq,2000,3.5,3.0,3.0,600,2.0,,100,10\n");
  EXPECT_EQ(big.field(), "lab.csv:2:aperture_x_mm (column 2)");
  EXPECT_EQ(big.allowed(), sift::core::format_range(sift::core::case_key("deck", "aperture_x_mm").range));
  EXPECT_EQ(big.allowed(), "(0, 1000]");
  // The feed zone lies on the deck, the absent one of start and length at its default (50 mm).
  auto e = error_of(head + ",zone_start_mm\n" + row + "580\n");
  EXPECT_EQ(e.field(), "lab.csv:2:zone_start_mm (column 11)");
  e = error_of(head + ",zone_start_mm,zone_length_mm\n" + row + "500,150\n");
  EXPECT_EQ(e.field(), "lab.csv:2:zone_length_mm (column 12)");
  e = error_of(head + ",zone_start_mm\n" + row + "601\n");
  EXPECT_EQ(e.field(), "lab.csv:2:zone_start_mm (column 11)");
  // Passed above the leaving particles (the trials when given); above fed is then allowed.
  e = error_of(head + ",leaving\n" + "sq,3.5,3.5,3.0,3.0,600,2.0,,100,90,80\n");
  EXPECT_EQ(e.field(), "lab.csv:2:passed (column 10)");
  EXPECT_EQ(e.allowed(), "at most leaving = 80");
  EXPECT_NO_THROW(parse_measured_csv(head + ",leaving\nsq,3.5,3.5,3.0,3.0,600,2.0,,100,110,120\n"));
}

TEST(MeasuredCsv, PerDesignAndPerClassColumnsAgreeAcrossRows) {
  const std::string head = kHeader.substr(0, kHeader.size() - 1);
  // A design's incline differs on its second row (another class).
  auto e =
      error_of(head + ",incline_deg\nsq,3.5,3.5,3,3,600,2.0,,100,10,15\nsq,3.5,3.5,3,3,600,1.0,,100,90,10\n");
  EXPECT_EQ(e.field(), "lab.csv:3:incline_deg (column 11)");
  EXPECT_EQ(e.value(), "10");
  EXPECT_NE(e.allowed().find("line 2 (15)"), std::string::npos) << e.allowed();
  // Given on one row, empty on another.
  e = error_of(head + ",width_mm\nsq,3.5,3.5,3,3,600,2.0,,100,10,65\nsq,3.5,3.5,3,3,600,1.0,,100,90,\n");
  EXPECT_EQ(e.field(), "lab.csv:3:width_mm (column 11)");
  EXPECT_EQ(e.value(), "(empty)");
  // A class's dispersion differs between its overall and segment rows.
  e = error_of(head + ",dispersion\nsq,3.5,3.5,3,3,600,2.0,,100,10,2\nsq,3.5,3.5,3,3,600,2.0,1,100,10,3\n");
  EXPECT_EQ(e.field(), "lab.csv:3:dispersion (column 11)");
  // Mass fractions on some classes only, and not summing to 1.
  e = error_of(head +
               ",mass_fraction\nsq,3.5,3.5,3,3,600,2.0,,100,10,0.5\nsq,3.5,3.5,3,3,600,1.0,,100,90,\n");
  EXPECT_EQ(e.field(), "lab.csv:3:mass_fraction (column 11)");
  e = error_of(head +
               ",mass_fraction\nsq,3.5,3.5,3,3,600,2.0,,100,10,0.5\nsq,3.5,3.5,3,3,600,1.0,,100,90,0.4\n");
  EXPECT_EQ(e.field(), "lab.csv:2:mass_fraction (column 11)");
  EXPECT_EQ(e.value(), "(sum 0.9)");
  // Two designs may differ.
  EXPECT_NO_THROW(parse_measured_csv(head + ",width_mm\nsq,3.5,3.5,3,3,600,2.0,,100,10,65\n"
                                            "sl,3.5,7,3,6,600,2.0,,100,10,52\n"));
}

TEST(MeasuredCsv, WriterRoundTripKeepsWholeCountsWhole) {
  const std::string text = kHeader +
                           "slot,3.5,7,3.0,6.0,600,2.0,1,800,500\n"
                           "slot,3.5,7,3.0,6.0,600,2.0,3,800,100\n"
                           "slot,3.5,7,3.0,6.0,600,1.0,2,300,300\n";
  const auto first = parse_measured_csv(text, "lab.csv");
  const std::string written = sift::core::format_measured_csv(first);
  std::string header;
  for (const auto& c : sift::core::measured_csv_columns()) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(written.substr(0, written.find('\n')), header);
  EXPECT_EQ(header.substr(0, kHeader.size() - 1), kHeader.substr(0, kHeader.size() - 1));  // required first
  EXPECT_NE(written.find("slot,3.5,7,3,6,600,2,3,800,100,"), std::string::npos) << written;
  EXPECT_NE(written.find("slot,3.5,7,3,6,600,2,2,800,0,"), std::string::npos) << written;
  const auto again = parse_measured_csv(written, "written.csv");
  ASSERT_EQ(again.size(), 1u);
  ASSERT_EQ(again[0].passing.classes.size(), 2u);
  EXPECT_EQ(again[0].segments, 3);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto &a = first[0].passing.classes[i], &b = again[0].passing.classes[i];
    EXPECT_EQ(a.diameter, b.diameter);
    EXPECT_EQ(a.fed_count, b.fed_count);
    EXPECT_EQ(a.passed_count, b.passed_count);
    EXPECT_EQ(a.fraction_passing, b.fraction_passing);
    EXPECT_EQ(a.along_deck_fraction, b.along_deck_fraction);
    EXPECT_NEAR(first[0].feed.classes[i].mass_fraction, again[0].feed.classes[i].mass_fraction, 1e-15);
  }
  EXPECT_EQ(again[0].design.incline_rad, first[0].design.incline_rad);
}

TEST(MeasuredCsv, WriterRejectsWhatTheFormatCannotHold) {
  auto m = parse_measured_csv(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,1000,900\n", "lab.csv");
  auto bad = m;
  bad[0].design.name = "a,b";
  EXPECT_THROW(sift::core::format_measured_csv(bad), InputError);
  bad = m;
  bad[0].passing.classes[0].fed_count = 0;  // a fraction passing without counts behind it
  bad[0].passing.classes[0].passed_count = 0;
  EXPECT_THROW(sift::core::format_measured_csv(bad), InputError);
  bad = m;
  bad[0].feed.classes[0].diameter = 3e-3;  // the class is not in the feed
  EXPECT_THROW(sift::core::format_measured_csv(bad), InputError);
  EXPECT_THROW(sift::core::measured_from_prediction(m[0].passing, m[0].feed, 0.0), InputError);
}

TEST(MeasuredCsv, WriterRefusesWhatWouldNotReadBack) {
  auto m = parse_measured_csv(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,1000,900\n", "lab.csv");
  m[0].feed.zone_start = 0.58;  // + the default 50 mm zone: off the 600 mm deck
  try {
    sift::core::format_measured_csv(m);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.field().find("zone_length_mm"), std::string::npos) << e.field();
    EXPECT_NE(e.allowed().find("would not read back"), std::string::npos) << e.allowed();
  }
  // No designs: the header alone.
  EXPECT_EQ(sift::core::format_measured_csv({}).find('\n'), sift::core::format_measured_csv({}).size() - 1);
}
