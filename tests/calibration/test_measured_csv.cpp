// Measured passings from CSV: a valid file becomes designs with counts; every malformed entry is an
// InputError naming the line and column.
#include <gtest/gtest.h>

#include <string>

#include "sift/core/errors.hpp"
#include "sift/core/measured_csv.hpp"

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
  e = error_of(kHeader + "sq,3.5,3.5,3.0,3.0,600,2.0,,0.9,0.5\n");  // fractions, not counts
  EXPECT_EQ(e.field(), "lab.csv:2:fed (column 9)");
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
  EXPECT_EQ(e.value(), "70.000000");
}
