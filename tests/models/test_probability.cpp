// Probability of passage per attempt: the limits every law must respect and hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sift/core/errors.hpp"
#include "sift/process_models/probability.hpp"
#include "sift/process_models/registry.hpp"

namespace pm = sift::process_models;
using sift::core::ScreenDesign;

namespace {

ScreenDesign design(double ax_mm, double ay_mm, double bx_mm, double by_mm, double t_mm = 1.0) {
  ScreenDesign s;
  s.aperture_x = ax_mm * 1e-3;
  s.aperture_y = ay_mm * 1e-3;
  s.bar_x = bx_mm * 1e-3;
  s.bar_y = by_mm * 1e-3;
  s.thickness = t_mm * 1e-3;
  return s;
}

/// Every registered law with a probability, at its defaults and at a shifted point inside its box.
std::vector<std::pair<pm::ModelEntry, std::vector<double>>> laws() {
  std::vector<std::pair<pm::ModelEntry, std::vector<double>>> out;
  for (const auto& m : pm::model_registry()) {
    if (!m.probability) continue;
    out.emplace_back(m, m.defaults());
    auto shifted = m.defaults();
    for (std::size_t k = 0; k < shifted.size(); ++k)
      shifted[k] = m.parameters[k].lower + 0.7 * (m.parameters[k].upper - m.parameters[k].lower);
    out.emplace_back(m, shifted);
  }
  return out;
}

const std::vector<ScreenDesign> kDesigns = {design(3.5, 3.5, 3.0, 3.0), design(3.5, 7.0, 3.0, 4.43),
                                            design(7.0, 3.5, 4.43, 3.0), design(3.5, 10.5, 3.0, 6.0, 0.0)};

}  // namespace

TEST(Probability, ZeroWhenTheSphereDoesNotFit) {
  for (const auto& [m, theta] : laws()) {
    for (const auto& s : kDesigns) {
      const double a_min = std::min(s.aperture_x, s.aperture_y);
      for (double f : {1.0, 1.0001, 1.5, 3.0}) EXPECT_EQ(m.probability(s, f * a_min, theta), 0.0) << m.name;
    }
  }
}

// The single-particle law of every model (for most models the same as its p; for the bed-* models the law
// without the bed ratio, which may raise or lower p on purpose) has the geometric limits.
TEST(Probability, TendsToOpenAreaForVanishingSpheres) {
  for (const auto& [m, theta] : laws()) {
    for (auto s : kDesigns) {
      // The approach-angle law is foreshortened by the plate thickness; on a thin plate it must reach
      // the open area too.
      s.thickness = 0.0;
      // d = 1e-9 m: the size factor differs from 1 by ~d/a ~ 3e-7, so 1e-5 relative is ample.
      EXPECT_NEAR(m.single_particle(s, 1e-9, theta), s.open_area(), 1e-5 * s.open_area()) << m.name;
    }
  }
}

TEST(Probability, FallsMonotonicallyWithDiameterAndStaysBelowOpenArea) {
  for (const auto& [m, theta] : laws()) {
    for (const auto& s : kDesigns) {
      double prev = m.single_particle(s, 0.0, theta);
      for (int k = 1; k <= 400; ++k) {
        const double d = 4e-3 * k / 400.0;
        const double p = m.single_particle(s, d, theta);
        EXPECT_LE(p, prev + 1e-15) << m.name << " d = " << d;
        EXPECT_GE(p, 0.0);
        EXPECT_LE(p, s.open_area() + 1e-15);
        prev = p;
      }
    }
  }
}

TEST(Probability, GeometricHandValues) {
  // Square 3.5 mm, bars 3 mm, d = 2 mm: (1.5 x 1.5) / (6.5 x 6.5) = 2.25 / 42.25.
  EXPECT_NEAR(pm::GeometricProbability::probability(design(3.5, 3.5, 3, 3), 2e-3, {}), 2.25 / 42.25, 1e-15);
  // Slot 3.5 x 7 mm, bars 3 x 4 mm, d = 3 mm: (0.5 x 4) / (6.5 x 11) = 2 / 71.5.
  EXPECT_NEAR(pm::GeometricProbability::probability(design(3.5, 7, 3, 4), 3e-3, {}), 2.0 / 71.5, 1e-15);
}

TEST(Probability, ExponentHandValueAndGeometricAtOne) {
  const auto s = design(3.5, 3.5, 3, 3);
  const double one = 1.0, two = 2.0;
  EXPECT_NEAR(pm::ExponentProbability::probability(s, 2e-3, {&one, 1}),
              pm::GeometricProbability::probability(s, 2e-3, {}), 1e-15);
  // OA [(1 - 2/3.5)^2]^2 = (12.25/42.25) (1.5/3.5)^4.
  EXPECT_NEAR(pm::ExponentProbability::probability(s, 2e-3, {&two, 1}),
              12.25 / 42.25 * std::pow(1.5 / 3.5, 4), 1e-15);
}

TEST(Probability, ApproachAngleHandValue) {
  const auto s = design(3.5, 3.5, 3, 3, 1.0);
  const double zero = 0.0, theta = 0.5;
  EXPECT_NEAR(pm::ApproachAngleProbability::probability(s, 2e-3, {&zero, 1}),
              pm::GeometricProbability::probability(s, 2e-3, {}), 1e-15);
  // a_y,eff = 3.5 cos 0.5 - 1 sin 0.5 = 3.0715 - 0.4794 = 2.5921 mm (computed below from the terms);
  // p = (3.5 - 2)(a_y,eff - 2) / (6.5 x 6.5 cos 0.5).
  const double ay = 3.5 * std::cos(0.5) - std::sin(0.5);
  EXPECT_NEAR(ay, 2.5921, 1e-4);
  EXPECT_NEAR(pm::ApproachAngleProbability::probability(s, 2e-3, {&theta, 1}),
              1.5 * (ay - 2.0) / (42.25 * std::cos(0.5)), 1e-14);
  // A 2.6 mm sphere no longer fits the foreshortened window although it fits the aperture.
  EXPECT_EQ(pm::ApproachAngleProbability::probability(s, 2.6e-3, {&theta, 1}), 0.0);
}

TEST(Probability, ShapeLawSeesOrientationToTheFlow) {
  const double k_s[2] = {1.5, 1.0};
  const double k_only = 1.5;
  const auto square = design(3.5, 3.5, 3, 3);
  // A square aperture has r = 1: the shape sensitivity does not matter.
  EXPECT_NEAR(pm::ShapeProbability::probability(square, 2e-3, k_s),
              pm::ExponentProbability::probability(square, 2e-3, {&k_only, 1}), 1e-15);
  // The same slot along and across the flow: the geometric law cannot tell them apart, the shape law can.
  const auto along = design(3.5, 7, 3, 4.43), across = design(7, 3.5, 4.43, 3);
  EXPECT_NEAR(pm::GeometricProbability::probability(along, 3e-3, {}),
              pm::GeometricProbability::probability(across, 3e-3, {}), 1e-15);
  EXPECT_GT(pm::ShapeProbability::probability(along, 3e-3, k_s),
            pm::ShapeProbability::probability(across, 3e-3, k_s));
  // Hand value along the flow: exponent 1.5 x 2^-1 = 0.75 on (1 - 3/3.5)(1 - 3/7).
  const double oa = 3.5 * 7 / (6.5 * 11.43);
  EXPECT_NEAR(pm::ShapeProbability::probability(along, 3e-3, k_s),
              oa * std::pow((0.5 / 3.5) * (4.0 / 7.0), 0.75), 1e-14);
}

TEST(Probability, BedRatioScalesTheSingleParticleLawAndStaysAProbability) {
  const auto m = pm::find_model("bed-shape-constant");
  const auto s = design(3.5, 7.0, 3.0, 4.43);
  auto theta = m.defaults();  // bed_ratio 1, slope 0: the bed passes like single particles
  for (double d : {0.5e-3, 2e-3, 3.2e-3})
    EXPECT_EQ(m.probability(s, d, theta), m.single_particle(s, d, theta));
  const std::size_t r0 = m.parameter_index("bed_ratio", "test"),
                    r1 = m.parameter_index("bed_ratio_slope", "test");
  theta[r0] = 0.5;
  theta[r1] = -2.0;
  // At d = a_min / 2 the ratio is rho0 alone; at d = a_min the slope adds exp(-2 x 0.5).
  EXPECT_NEAR(m.probability(s, 1.75e-3, theta), 0.5 * m.single_particle(s, 1.75e-3, theta), 1e-15);
  EXPECT_NEAR(m.probability(s, 3.0e-3, theta),
              0.5 * std::exp(-2.0 * (3.0 / 3.5 - 0.5)) * m.single_particle(s, 3.0e-3, theta), 1e-15);
  theta[r0] = 50.0;  // a large ratio is capped at a certainty
  EXPECT_LE(m.probability(s, 0.5e-3, theta), 1.0);
}

TEST(Parameters, CheckRejectsOutOfBoundsAndWrongCounts) {
  const auto m = pm::find_model("exponent-constant");
  EXPECT_NO_THROW(pm::check_parameters(m.parameters, m.defaults()));
  EXPECT_THROW(pm::check_parameters(m.parameters, std::vector<double>{1.0}), sift::core::InputError);
  try {
    pm::check_parameters(m.parameters, std::vector<double>{10.0, 100.0});
    FAIL() << "no InputError";
  } catch (const sift::core::InputError& e) {
    EXPECT_EQ(e.field(), "exponent");
  }
  EXPECT_THROW(pm::find_model("no-such-model"), sift::core::InputError);
}
