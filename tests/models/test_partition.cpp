// Partition curve summaries (reference stream: oversize) and the Whiten and Plitt curve forms.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sift/process_models/partition.hpp"

namespace pm = sift::process_models;

TEST(Partition, CutSizeInterpolatesInLogDiameter) {
  const std::vector<double> d = {1e-3, 2e-3, 4e-3};
  const std::vector<double> e = {0.0, 0.4, 0.8};
  // 0.5 lies a quarter of the way from 0.4 to 0.8, i.e. at ln d = ln 2 + 0.25 ln 2: d = 2^1.25 mm.
  EXPECT_NEAR(pm::partition_size(d, e, 0.5), std::pow(2.0, 1.25) * 1e-3, 1e-15);
  // 0.25 lies 5/8 of the way from 1 to 2 mm in ln d.
  EXPECT_NEAR(pm::partition_size(d, e, 0.25), std::pow(2.0, 0.625) * 1e-3, 1e-15);
  EXPECT_TRUE(std::isnan(pm::partition_size(d, e, 0.9)));  // never reached
  const auto s = pm::summarize_partition(d, e);
  EXPECT_NEAR(s.ep, 0.5 * (s.d75 - s.d25), 1e-18);
  EXPECT_NEAR(s.imperfection, s.ep / s.d50, 1e-15);
  EXPECT_NEAR(s.sharpness, s.d25 / s.d75, 1e-15);
  EXPECT_TRUE(std::isnan(s.d75) == false);
}

TEST(Partition, SummaryOfAPlittCurve) {
  // A finely sampled Plitt curve: interpolation error is second order in the class spacing (1 %), so
  // the cut size is recovered to ~1e-4 relative; the quartiles follow from E = 1 - exp(-ln2 x^m).
  const double d50c = 2.7e-3, m = 4.0;
  std::vector<double> d, e;
  for (int k = 0; k < 200; ++k) {
    d.push_back(1e-3 * std::pow(1.01, k));
    e.push_back(pm::plitt_partition(d.back(), d50c, m));
  }
  const auto s = pm::summarize_partition(d, e);
  EXPECT_NEAR(s.d50, d50c, 1e-4 * d50c);
  const double d25 = d50c * std::pow(-std::log(0.75) / std::log(2.0), 1 / m);
  const double d75 = d50c * std::pow(-std::log(0.25) / std::log(2.0), 1 / m);
  EXPECT_NEAR(s.d25, d25, 1e-4 * d25);
  EXPECT_NEAR(s.d75, d75, 1e-4 * d75);
}

TEST(Partition, WhitenCurveShape) {
  const double d50c = 3e-3;
  EXPECT_NEAR(pm::whiten_partition(d50c, d50c, 4.0, 0.0), 0.5, 1e-15);
  EXPECT_NEAR(pm::whiten_partition(d50c, d50c, 4.0, 0.2), 0.6, 1e-15);  // B + (1 - B)/2
  EXPECT_NEAR(pm::whiten_partition(0.0, d50c, 4.0, 0.1), 0.1, 1e-15);   // fines: the bypass only
  EXPECT_NEAR(pm::whiten_partition(1.0, d50c, 4.0, 0.0), 1.0, 1e-12);   // coarse: all to oversize
  // Hand value: alpha = 2, x = 0.5: (e - 1) / (e + e^2 - 2).
  EXPECT_NEAR(pm::whiten_partition(1.5e-3, d50c, 2.0, 0.0),
              (std::exp(1.0) - 1) / (std::exp(1.0) + std::exp(2.0) - 2), 1e-15);
  double prev = 0;
  for (int k = 1; k < 100; ++k) {
    const double v = pm::whiten_partition(k * 1e-4, d50c, 6.0, 0.05);
    EXPECT_GT(v, prev);
    prev = v;
  }
}
