// Contact geometry of a sphere against the perforated plate: one touch per touching feature, no doubled force
// where features meet, a continuous force as a sphere slides over rims and corners, and sane output for any
// input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "sift/core/errors.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/dem/deck.hpp"
#include "sift/dem/perforated_deck.hpp"

namespace {

using sift::core::ScreenDesign;
using sift::dem::DeckTouch;
using sift::dem::kBackWall;
using sift::dem::kBottomFace;
using sift::dem::kDischargeEdge;
using sift::dem::kMaxDeckTouches;
using sift::dem::kTopFace;
using sift::dem::PerforatedDeck;
using sift::dem::Vec3;

constexpr double kMm = 1e-3;

// A rectangular-hole deck with every dimension different, so that a swapped x/y or a wrong wall shows up:
// holes 4 x 6 mm, bars 2 x 3 mm (pitches 6 x 9 mm), ten holes across 60 mm, plate 1 mm thick, 100 mm long.
ScreenDesign rect_design() {
  ScreenDesign d;
  d.aperture_x = 4.0 * kMm;
  d.aperture_y = 6.0 * kMm;
  d.bar_x = 2.0 * kMm;
  d.bar_y = 3.0 * kMm;
  d.width = 60.0 * kMm;
  d.length = 100.0 * kMm;
  d.thickness = 1.0 * kMm;
  return d;
}

// The reference paper's square 3.5 mm hole with 3 mm bars (the ScreenDesign defaults).
ScreenDesign square_design() {
  return ScreenDesign{};
}

struct Result {
  std::vector<DeckTouch> touches;
  Vec3 proxy;         // sum of overlap^{3/2} * normal: proportional to the elastic normal force
  double scalar = 0;  // sum of overlap^{3/2}
};

Result eval(const PerforatedDeck& deck, const Vec3& c, double r) {
  std::array<DeckTouch, kMaxDeckTouches> buf{};
  const int n = deck.touches(c, r, buf.data());
  Result res;
  res.touches.assign(buf.begin(), buf.begin() + n);
  for (const DeckTouch& t : res.touches) {
    const double f = t.overlap * std::sqrt(t.overlap);
    res.proxy += f * t.normal;
    res.scalar += f;
  }
  return res;
}

double hertz(double overlap) {
  return overlap * std::sqrt(overlap);
}

const DeckTouch* find(const Result& r, std::int64_t feature) {
  for (const DeckTouch& t : r.touches)
    if (t.feature == feature) return &t;
  return nullptr;
}

// Relative tolerance for quantities computed in a handful of flops from mm-sized inputs: a few ulps of
// the largest term, with room for the sqrt/cbrt in between.
constexpr double kTight = 1e-12;

TEST(PerforatedDeck, HoleCountsAndLayout) {
  const PerforatedDeck deck(rect_design());
  EXPECT_EQ(deck.holes_x(), 10);
  // Hole j ends at 1.5 + 9 j + 6 mm < 100 mm for j <= 10: eleven rows.
  EXPECT_EQ(deck.holes_y(), 11);
  EXPECT_DOUBLE_EQ(deck.hole_x0(0), 1.0 * kMm);
  EXPECT_DOUBLE_EQ(deck.hole_y0(10), 91.5 * kMm);
  // The last hole's +x side is the seam bar's half at x = width - b_x / 2.
  EXPECT_NEAR(deck.hole_x0(9) + deck.aperture_x(), 59.0 * kMm, 1e-15);

  // floor(L / p_y) undercounts when one more hole fits with an end bar narrower than b_y / 2:
  // L = 107 mm, floor(107 / 9) = 11, but hole 11 ends at 106.5 mm < 107 mm.
  ScreenDesign d = rect_design();
  d.length = 107.0 * kMm;
  EXPECT_EQ(PerforatedDeck(d).holes_y(), 12);
  // A hole ending exactly at L would be open to the discharge with no far wall: not counted.
  d.length = 106.5 * kMm;
  EXPECT_EQ(PerforatedDeck(d).holes_y(), 11);
  // A plate "without ends" (the periodic bench bed's length 1e9 m) must not overflow the row count.
  d.length = 1e9;
  const PerforatedDeck endless(d);
  EXPECT_GT(endless.holes_y(), 100000000);
  EXPECT_EQ(endless.hole_at(3.0 * kMm, endless.hole_y0(123456789) + 1.0 * kMm), 123456789LL * 10);
  // Too short for any hole.
  d.length = 7.0 * kMm;
  EXPECT_EQ(PerforatedDeck(d).holes_y(), 0);
}

TEST(PerforatedDeck, RejectsDesignsItCannotRepresent) {
  ScreenDesign d = rect_design();
  d.width = 61.0 * kMm;  // not a whole number of 6 mm pitches: the X wrap would have a seam
  EXPECT_THROW(PerforatedDeck{d}, sift::core::InputError);
  d = rect_design();
  d.thickness = 0.0;
  EXPECT_THROW(PerforatedDeck{d}, sift::core::InputError);
  d = rect_design();
  d.bar_y = 0.0;
  EXPECT_THROW(PerforatedDeck{d}, sift::core::InputError);
  // The reference design (65 mm = ten 6.5 mm pitches) is accepted despite 0.065 / 0.0065 rounding.
  EXPECT_NO_THROW(PerforatedDeck{square_design()});
  // One pitch exactly, where a_x + b_x in metres comes out an ulp above the width given in mm.
  d = rect_design();
  d.aperture_x = 4.2 * kMm;
  d.bar_x = 5.55 * kMm;
  d.width = 9.75 * kMm;
  ASSERT_GT(d.aperture_x + d.bar_x, d.width);  // the rounding this case is about
  EXPECT_NO_THROW(PerforatedDeck{d});
  EXPECT_EQ(PerforatedDeck(d).holes_x(), 1);
  d.width = 9.0 * kMm;  // less than one pitch
  EXPECT_THROW(PerforatedDeck{d}, sift::core::InputError);
}

TEST(PerforatedDeck, HoleAtBarsAndHoles) {
  const PerforatedDeck deck(rect_design());
  for (int j = 0; j < deck.holes_y(); ++j) {
    for (int i = 0; i < deck.holes_x(); ++i) {
      const double xc = deck.hole_x0(i) + 2.0 * kMm, yc = deck.hole_y0(j) + 3.0 * kMm;
      EXPECT_EQ(deck.hole_at(xc, yc), j * 10 + i);
      // Just inside each side still belongs to the hole, just outside is bar.
      EXPECT_EQ(deck.hole_at(deck.hole_x0(i) + 1e-9, yc), j * 10 + i);
      EXPECT_EQ(deck.hole_at(deck.hole_x0(i) - 1e-9, yc), -1);
      EXPECT_EQ(deck.hole_at(xc, deck.hole_y0(j) + 6.0 * kMm - 1e-9), j * 10 + i);
      EXPECT_EQ(deck.hole_at(xc, deck.hole_y0(j) + 6.0 * kMm + 1e-9), -1);
    }
  }
  EXPECT_EQ(deck.hole_at(3.0 * kMm, 1.0 * kMm), -1);    // feed-end bar (y < b_y / 2 + ...)
  EXPECT_EQ(deck.hole_at(3.0 * kMm, -1.0 * kMm), -1);   // behind the back wall
  EXPECT_EQ(deck.hole_at(3.0 * kMm, 98.0 * kMm), -1);   // end bar after the last row (ends at 97.5 mm)
  EXPECT_EQ(deck.hole_at(3.0 * kMm, 101.0 * kMm), -1);  // past the discharge end
}

TEST(PerforatedDeck, XPeriodicity) {
  const PerforatedDeck deck(rect_design());
  const double w = deck.width();
  const double yc = deck.hole_y0(4) + 3.0 * kMm;
  // The bar straddling the seam: solid on both sides of x = 0.
  EXPECT_EQ(deck.hole_at(0.0, yc), -1);
  EXPECT_EQ(deck.hole_at(0.99 * kMm, yc), -1);
  EXPECT_EQ(deck.hole_at(w - 0.99 * kMm, yc), -1);
  EXPECT_EQ(deck.hole_at(w - 1e-12, yc), -1);
  EXPECT_EQ(deck.hole_at(1.01 * kMm, yc), 4 * 10 + 0);
  EXPECT_EQ(deck.hole_at(w - 1.01 * kMm, yc), 4 * 10 + 9);

  // A sphere near hole 0's -x wall and its mirror image near hole 9's +x wall see the same seam bar.
  const double r = 1.0 * kMm, z = 0.5 * kMm, s = 0.3 * kMm;
  const Result left = eval(deck, {deck.hole_x0(0) + s, yc, z}, r);
  const Result right = eval(deck, {w - deck.hole_x0(0) - s, yc, z}, r);
  ASSERT_EQ(left.touches.size(), 1u);
  ASSERT_EQ(right.touches.size(), 1u);
  EXPECT_EQ(left.touches[0].feature, PerforatedDeck::wall_feature(40, PerforatedDeck::kWallMinusX));
  EXPECT_EQ(right.touches[0].feature, PerforatedDeck::wall_feature(49, PerforatedDeck::kWallPlusX));
  EXPECT_NEAR(left.touches[0].overlap, right.touches[0].overlap, kTight * r);
  EXPECT_NEAR(left.touches[0].normal.x, -right.touches[0].normal.x, kTight);
  EXPECT_NEAR(left.touches[0].normal.z, right.touches[0].normal.z, kTight);

  // A centre a rounding step outside [0, width) is treated as its periodic image.
  for (double dx : {1e-9, 0.3 * kMm, 1.5 * kMm}) {
    const Result inside = eval(deck, {w - dx, yc, z}, r);
    const Result outside = eval(deck, {-dx, yc, z}, r);
    ASSERT_EQ(inside.touches.size(), outside.touches.size()) << dx;
    for (std::size_t k = 0; k < inside.touches.size(); ++k) {
      EXPECT_EQ(inside.touches[k].feature, outside.touches[k].feature);
      // The wrap costs one rounding of x (ulp of 60 mm ~ 7e-18 m), far below the tolerance.
      EXPECT_NEAR(inside.touches[k].overlap, outside.touches[k].overlap, 1e-15);
    }
  }
}

TEST(PerforatedDeck, RestingOnBarIsOneTopFaceTouch) {
  const PerforatedDeck deck(rect_design());
  const double r = 1.0 * kMm;
  // Over an X bar, a Y bar and a bar crossing; close to a rim but with the centre still over solid.
  const std::array<std::array<double, 2>, 4> spots = {{
      {deck.hole_x0(3) - 1.0 * kMm, deck.hole_y0(5) + 3.0 * kMm},
      {deck.hole_x0(3) + 2.0 * kMm, deck.hole_y0(5) - 1.5 * kMm},
      {deck.hole_x0(3) - 1.0 * kMm, deck.hole_y0(5) - 1.5 * kMm},
      {deck.hole_x0(3) - 1e-7, deck.hole_y0(5) + 1e-7},
  }};
  for (const auto& xy : spots) {
    for (double z : {0.999 * r, 0.9 * r, 0.2 * r}) {
      const Result res = eval(deck, {xy[0], xy[1], z}, r);
      ASSERT_EQ(res.touches.size(), 1u) << xy[0] << " " << xy[1] << " " << z;
      EXPECT_EQ(res.touches[0].feature, kTopFace);
      EXPECT_EQ(res.touches[0].normal, (Vec3{0.0, 0.0, 1.0}));
      EXPECT_NEAR(res.touches[0].overlap, r - z, kTight * r);
    }
    EXPECT_TRUE(eval(deck, {xy[0], xy[1], 1.0001 * r}, r).touches.empty());
  }
  // Under a bar: the bottom face, normal -z, overlap R - (-t - z).
  const double t = deck.thickness();
  const Result below = eval(deck, {spots[0][0], spots[0][1], -t - 0.7 * r}, r);
  ASSERT_EQ(below.touches.size(), 1u);
  EXPECT_EQ(below.touches[0].feature, kBottomFace);
  EXPECT_EQ(below.touches[0].normal, (Vec3{0.0, 0.0, -1.0}));
  EXPECT_NEAR(below.touches[0].overlap, 0.3 * r, kTight * r);
}

TEST(PerforatedDeck, SphereSeatedInRectangularHoleTouchesFourRims) {
  const PerforatedDeck deck(rect_design());
  const double ax = 4.0 * kMm, ay = 6.0 * kMm, r = 4.0 * kMm, h = 2.5 * kMm;
  const std::int64_t hole = 5 * 10 + 3;
  const Vec3 c{deck.hole_x0(3) + ax / 2, deck.hole_y0(5) + ay / 2, h};
  const Result res = eval(deck, c, r);
  // Hand computation: the rims are at horizontal distance a_x / 2 = 2 mm and a_y / 2 = 3 mm from the axis,
  // so the touching rim points are at distance sqrt(2^2 + 2.5^2) = 3.2016 mm and sqrt(3^2 + 2.5^2) =
  // 3.9051 mm; the corners at sqrt(2^2 + 3^2 + 2.5^2) = 4.387 mm > R are not reached.
  const double dx = std::sqrt(4.0 + 6.25) * kMm, dy = std::sqrt(9.0 + 6.25) * kMm;
  ASSERT_EQ(res.touches.size(), 4u);
  std::set<std::int64_t> features;
  for (const DeckTouch& t : res.touches) features.insert(t.feature);
  EXPECT_EQ(features.size(), 4u);
  for (int w = 0; w < 4; ++w) {
    const DeckTouch* t = find(res, PerforatedDeck::wall_feature(hole, w));
    ASSERT_NE(t, nullptr) << w;
    const bool x_wall = w < 2;
    const double d = x_wall ? dx : dy;
    EXPECT_NEAR(t->overlap, r - d, kTight * r) << w;
    // Normal from the rim point (at height 0, a/2 out) to the centre: Pythagoras in the wall's plane.
    const double horizontal = (x_wall ? ax : ay) / 2 / d;
    const double sign = (w % 2 == 0) ? 1.0 : -1.0;
    EXPECT_NEAR(x_wall ? t->normal.x : t->normal.y, sign * horizontal, kTight) << w;
    EXPECT_NEAR(x_wall ? t->normal.y : t->normal.x, 0.0, kTight) << w;
    EXPECT_NEAR(t->normal.z, h / d, kTight) << w;
  }
  // Centred: the horizontal parts cancel, the summed normal and the force proxy are vertical.
  Vec3 sum;
  for (const DeckTouch& t : res.touches) sum += t.normal;
  EXPECT_NEAR(sum.x, 0.0, kTight);
  EXPECT_NEAR(sum.y, 0.0, kTight);
  EXPECT_NEAR(sum.z, 2.0 * h / dx + 2.0 * h / dy, kTight);
  EXPECT_NEAR(res.proxy.x, 0.0, kTight * hertz(r));
  EXPECT_NEAR(res.proxy.y, 0.0, kTight * hertz(r));
}

TEST(PerforatedDeck, SphereSeatedInSquareHoleHasEqualOverlaps) {
  const PerforatedDeck deck(square_design());
  const double a = 3.5 * kMm, r = 2.5 * kMm, overlap = 1e-5;
  // Where a d = 5 mm sphere rests with overlap 10 um on a 3.5 mm hole: (R - overlap)^2 = (a/2)^2 + h^2.
  const double h = std::sqrt((r - overlap) * (r - overlap) - a * a / 4);
  const Vec3 c{deck.hole_x0(2) + a / 2, deck.hole_y0(7) + a / 2, h};
  const Result res = eval(deck, c, r);
  ASSERT_EQ(res.touches.size(), 4u);
  std::set<std::int64_t> features;
  for (const DeckTouch& t : res.touches) {
    features.insert(t.feature);
    // The overlap is a small difference of mm-sized lengths: ~1e-16 m of rounding, 1e-11 relative.
    EXPECT_NEAR(t.overlap, overlap, 1e-15);
    EXPECT_NEAR(t.normal.z, h / (r - overlap), kTight);
  }
  EXPECT_EQ(features.size(), 4u);
  EXPECT_NEAR(res.proxy.x, 0.0, kTight * hertz(overlap));
  EXPECT_NEAR(res.proxy.y, 0.0, kTight * hertz(overlap));
  EXPECT_NEAR(res.proxy.z, 4.0 * hertz(overlap) * h / (r - overlap), kTight * hertz(overlap));
}

TEST(PerforatedDeck, SmallSphereInHoleCornerTouchesTwoWalls) {
  const PerforatedDeck deck(rect_design());
  const double r = 0.3 * kMm;
  const std::int64_t hole = 2 * 10 + 6;
  // Below the top, 0.25 mm from the -x wall and 0.28 mm from the -y wall: the corner edge is at 0.375 mm > R.
  const Vec3 c{deck.hole_x0(6) + 0.25 * kMm, deck.hole_y0(2) + 0.28 * kMm, -0.5 * kMm};
  const Result res = eval(deck, c, r);
  ASSERT_EQ(res.touches.size(), 2u);
  const DeckTouch* tx = find(res, PerforatedDeck::wall_feature(hole, PerforatedDeck::kWallMinusX));
  const DeckTouch* ty = find(res, PerforatedDeck::wall_feature(hole, PerforatedDeck::kWallMinusY));
  ASSERT_NE(tx, nullptr);
  ASSERT_NE(ty, nullptr);
  EXPECT_EQ(tx->normal, (Vec3{1.0, 0.0, 0.0}));
  EXPECT_EQ(ty->normal, (Vec3{0.0, 1.0, 0.0}));
  EXPECT_NEAR(tx->overlap, 0.05 * kMm, kTight * r);
  EXPECT_NEAR(ty->overlap, 0.02 * kMm, kTight * r);
  // The same in the opposite corner, against the +x and +y walls.
  const Vec3 c2{deck.hole_x0(6) + 4.0 * kMm - 0.25 * kMm, deck.hole_y0(2) + 6.0 * kMm - 0.28 * kMm,
                -0.5 * kMm};
  const Result res2 = eval(deck, c2, r);
  ASSERT_EQ(res2.touches.size(), 2u);
  const DeckTouch* px = find(res2, PerforatedDeck::wall_feature(hole, PerforatedDeck::kWallPlusX));
  const DeckTouch* py = find(res2, PerforatedDeck::wall_feature(hole, PerforatedDeck::kWallPlusY));
  ASSERT_NE(px, nullptr);
  ASSERT_NE(py, nullptr);
  EXPECT_EQ(px->normal, (Vec3{-1.0, 0.0, 0.0}));
  EXPECT_EQ(py->normal, (Vec3{0.0, -1.0, 0.0}));
}

// Slides a sphere at fixed height along a straight path in `steps` steps; returns the largest change of the
// force proxy between consecutive steps and checks it is never more than the single-plane value.
double slide(const PerforatedDeck& deck, Vec3 from, Vec3 to, double r, int steps, double bound) {
  double max_jump = 0;
  Vec3 prev;
  for (int k = 0; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    const Vec3 c = from + s * (to - from);
    const Result res = eval(deck, c, r);
    // "Never doubled": a plate with holes never pushes harder than the same plate without them. The slack is
    // rounding in the proxy (a few ulps of the single-plane value).
    EXPECT_LE(norm(res.proxy), bound * (1 + kTight)) << c.x << " " << c.y << " " << c.z;
    EXPECT_LE(res.scalar, bound * (1 + kTight)) << c.x << " " << c.y << " " << c.z;
    if (k > 0) max_jump = std::max(max_jump, norm(res.proxy - prev));
    prev = res.proxy;
  }
  return max_jump;
}

TEST(PerforatedDeck, SlidingOverRimEdgeIsContinuous) {
  const PerforatedDeck deck(rect_design());
  const double r = 1.0 * kMm, z = 0.8 * kMm;
  const double bound = hertz(r - z);
  // Across the -x rim of hole (3, 5) at mid-hole y (the Y walls 3 mm away are out of reach).
  const double x0 = deck.hole_x0(3), yc = deck.hole_y0(5) + 3.0 * kMm;
  const Vec3 from{x0 - 1.0 * kMm, yc, z}, to{x0 + 1.5 * kMm, yc, z};
  const double j1 = slide(deck, from, to, r, 1000, bound);
  const double j2 = slide(deck, from, to, r, 10000, bound);
  const double j3 = slide(deck, from, to, r, 100000, bound);
  // Continuous (indeed Lipschitz): ten times smaller steps give about ten times smaller jumps. A jump at the
  // rim would stay at its size whatever the step.
  EXPECT_LT(j2, 0.2 * j1);
  EXPECT_LT(j3, 0.2 * j2);
  // Steps of 25 nm across a 0.6 mm footprint: a continuous proxy moves by ~1e-4 of its size per step; a
  // genuine jump would be of the order of the proxy itself.
  EXPECT_LT(j3, 1e-3 * bound);
  // And the sphere does feel the rim: far inside the column the touch is gone.
  EXPECT_TRUE(eval(deck, to, r).touches.empty());
}

TEST(PerforatedDeck, SlidingOverHoleCornerIsNotDoubled) {
  // A naive "one touch per wall" gives two full touches just inside the column near a corner (both rims are
  // at about the sphere's height): twice the force felt just outside. These paths cross the column boundary
  // within the contact footprint of a corner.
  const PerforatedDeck deck(rect_design());
  const double r = 1.0 * kMm, z = 0.9 * kMm;  // footprint radius sqrt(R^2 - z^2) = 0.44 mm
  const double bound = hertz(r - z);
  const double x0 = deck.hole_x0(3), y0 = deck.hole_y0(5);
  struct Path {
    Vec3 from, to;
  };
  const std::vector<Path> paths = {
      {{x0 - 0.5 * kMm, y0 + 0.05 * kMm, z}, {x0 + 1.0 * kMm, y0 + 0.05 * kMm, z}},  // over the -x rim
      {{x0 + 0.1 * kMm, y0 - 0.5 * kMm, z}, {x0 + 0.1 * kMm, y0 + 1.0 * kMm, z}},    // over the -y rim
      {{x0 - 0.5 * kMm, y0 - 0.5 * kMm, z}, {x0 + 1.0 * kMm, y0 + 1.0 * kMm, z}},    // through the corner
      {{x0 - 0.3 * kMm, y0 - 0.1 * kMm, z}, {x0 + 0.6 * kMm, y0 + 0.2 * kMm, z}},    // skew
      {{x0 + 0.2 * kMm, y0 + 0.01 * kMm, z}, {x0 + 0.01 * kMm, y0 + 0.2 * kMm, z}},  // across the diagonal
  };
  for (const Path& p : paths) {
    const double j1 = slide(deck, p.from, p.to, r, 1000, bound);
    const double j2 = slide(deck, p.from, p.to, r, 10000, bound);
    EXPECT_LT(j2, 0.2 * j1) << p.from.x << " " << p.from.y;
    // 0.15 um steps over a 0.44 mm footprint: ~1e-3 of the proxy per step; doubling would jump by ~1.
    EXPECT_LT(j2, 1e-2 * bound) << p.from.x << " " << p.from.y;
  }
  // Right at the corner inside the column the force is the flat plate's: one contact, not two.
  const Result at = eval(deck, {x0 + 1e-9, y0 + 1e-9, z}, r);
  EXPECT_NEAR(at.proxy.z, bound, 1e-6 * bound);
  // Well inside the column, where the footprint no longer covers the corner, both rims count in full.
  const Result apart = eval(deck, {x0 + 0.35 * kMm, y0 + 0.35 * kMm, z}, r);
  ASSERT_EQ(apart.touches.size(), 2u);
  const double d = std::sqrt(0.35 * 0.35 + 0.81) * kMm;  // corner at sqrt(2 * 0.35^2 + 0.81) mm > R
  for (const DeckTouch& t : apart.touches) EXPECT_NEAR(t.overlap, r - d, kTight * r);
}

TEST(PerforatedDeck, CornerBlendIsInclusionExclusion) {
  // Hand computation near the -x/-y corner of hole (3, 5), R = 1 mm, centre 0.1 mm and 0.2 mm inside the
  // column at z = 0.9 mm: the rims are at sqrt(0.1^2 + 0.9^2) and sqrt(0.2^2 + 0.9^2) mm, the corner vertex
  // at sqrt(0.1^2 + 0.2^2 + 0.9^2) mm, all within R. The corner's term hertz(R - d_c) is removed once, split
  // 0.1^2 / (0.1^2 + 0.2^2) = 0.2 to the -x wall and 0.8 to the -y wall (whose closest point is nearer the
  // corner's); the normals stay the geometric ones.
  const PerforatedDeck deck(rect_design());
  const double r = 1.0 * kMm;
  const double x0 = deck.hole_x0(3), y0 = deck.hole_y0(5);
  const Result res = eval(deck, {x0 + 0.1 * kMm, y0 + 0.2 * kMm, 0.9 * kMm}, r);
  const double dl = std::sqrt(0.01 + 0.81) * kMm, df = std::sqrt(0.04 + 0.81) * kMm,
               dc = std::sqrt(0.05 + 0.81) * kMm;
  const double fl = hertz(r - dl), ff = hertz(r - df), fc = hertz(r - dc);
  ASSERT_EQ(res.touches.size(), 2u);
  const DeckTouch* tl = find(res, PerforatedDeck::wall_feature(53, PerforatedDeck::kWallMinusX));
  const DeckTouch* tf = find(res, PerforatedDeck::wall_feature(53, PerforatedDeck::kWallMinusY));
  ASSERT_NE(tl, nullptr);
  ASSERT_NE(tf, nullptr);
  // hertz() of the reported overlap against the hand share: cbrt and the difference cost ~1e-13 relative.
  EXPECT_NEAR(hertz(tl->overlap), fl - 0.2 * fc, 1e-11 * fl);
  EXPECT_NEAR(hertz(tf->overlap), ff - 0.8 * fc, 1e-11 * fl);
  EXPECT_NEAR(res.scalar, fl + ff - fc, 1e-11 * fl);
  EXPECT_LT(res.scalar, hertz(r - 0.9 * kMm));  // and less than the flat plate, by convexity
  EXPECT_NEAR(tl->normal.x, 0.1 * kMm / dl, kTight);
  EXPECT_NEAR(tf->normal.y, 0.2 * kMm / df, kTight);
  EXPECT_NEAR(tf->normal.z, 0.9 * kMm / df, kTight);
}

TEST(PerforatedDeck, ForceIsLipschitzAcrossColumnBoundariesNearCorners) {
  // Pairs of centres 2h apart straddling a column boundary, anywhere near a corner, above the top or below
  // the bottom. A bound of K h with K = 16 (1.5 sqrt(R) + R^{3/2} / |e_z|) covers the slope of up to four
  // touches (d/dxi of xi^{3/2} is at most 1.5 sqrt(R), the normal turns at most at 1/distance <= 1/|e_z|);
  // a genuine jump would be of the order of the touch itself, >= hertz(0.02 R) ~ 1e-3 hertz(R).
  const PerforatedDeck deck(rect_design());
  const double t = deck.thickness();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double h = 1e-11;
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    const double r = (0.3 + 2.0 * u(rng)) * kMm;
    const int i = static_cast<int>(u(rng) * 10), j = static_cast<int>(u(rng) * 11);
    const double x0 = deck.hole_x0(i) + (u(rng) < 0.5 ? 0.0 : 4.0 * kMm);
    const double y0 = deck.hole_y0(j) + (u(rng) < 0.5 ? 0.0 : 6.0 * kMm);
    const double ez = (0.02 + 0.97 * u(rng)) * r;
    const double z = u(rng) < 0.5 ? ez : -t - ez;
    const bool across_x = u(rng) < 0.5;
    const double along = (u(rng) - 0.5) * 1.5 * r;
    Vec3 a, b;
    if (across_x) {
      a = {x0 - h, y0 + along, z};
      b = {x0 + h, y0 + along, z};
    } else {
      a = {x0 + along, y0 - h, z};
      b = {x0 + along, y0 + h, z};
    }
    const Result ra = eval(deck, a, r), rb = eval(deck, b, r);
    const double k_lip = 16.0 * (1.5 * std::sqrt(r) + hertz(r) / ez);
    EXPECT_LE(norm(ra.proxy - rb.proxy), k_lip * 2 * h) << a.x << " " << a.y << " " << a.z << " r " << r;
    checked += !ra.touches.empty();
  }
  EXPECT_GT(checked, 10000);  // most pairs do touch, so the check is not vacuous
}

TEST(PerforatedDeck, NeverPushesHarderThanAPlateWithoutHoles) {
  // Over random spots (away from the back wall and discharge end), above the top or below the bottom, the
  // force proxy of all touches together never exceeds the single plane's hertz(R - |e_z|). Spheres up to
  // 2.5x the hole's size, overlaps up to the radius: with a footprint under half the aperture the corner
  // blend alone keeps to the bound, beyond it (overlaps of a quarter of R and more) the deck's cap does.
  for (const ScreenDesign& design : {rect_design(), square_design()}) {
    const PerforatedDeck deck(design);
    const double t = deck.thickness();
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 100000; ++k) {
      const double r = (0.2 + 4.0 * u(rng)) * kMm;
      const double ez = u(rng) * r;
      const double z = u(rng) < 0.5 ? ez : -t - ez;
      const Vec3 c{u(rng) * deck.width(), r + u(rng) * (deck.length() - 2 * r), z};
      const Result res = eval(deck, c, r);
      // The bound from the deck's own view of the height: below the plate -t - ez + t is ez only to an ulp
      // of t, which matters for overlaps of nanometres.
      const double bound = hertz(r - (z > 0 ? z : -(z + t)));
      ASSERT_LE(res.scalar, bound * (1 + kTight)) << c.x << " " << c.y << " " << c.z << " r " << r;
    }
  }
}

TEST(PerforatedDeck, FallingThroughHole) {
  const PerforatedDeck deck(rect_design());
  const double t = deck.thickness(), amin = 4.0 * kMm;
  const double xc = deck.hole_x0(4) + 2.0 * kMm, yc = deck.hole_y0(6) + 3.0 * kMm;
  auto touches_on_the_way = [&](double x, double y, double r) {
    int steps_touching = 0;
    for (int k = 0; k <= 20000; ++k) {
      const double z = r + 1.0 * kMm - k * (2.0 * r + t + 2.0 * kMm) / 20000;
      steps_touching += !eval(deck, {x, y, z}, r).touches.empty();
    }
    return steps_touching;
  };
  // d < min(a): no touch at any height, through the centre or off it as long as it clears the walls.
  EXPECT_EQ(touches_on_the_way(xc, yc, 0.4999 * amin), 0);
  EXPECT_EQ(touches_on_the_way(xc, yc, 0.25 * amin), 0);
  EXPECT_EQ(touches_on_the_way(xc + 0.9 * kMm, yc - 1.9 * kMm, 1.0 * kMm), 0);
  // d >= min(a) (here by one part in 1e4; d = a exactly only grazes with zero overlap, which is no touch):
  // it touches on the way down, the X walls while it is level with the plate.
  EXPECT_GT(touches_on_the_way(xc, yc, 0.5001 * amin), 0);
  EXPECT_GT(touches_on_the_way(xc, yc, 0.6 * amin), 0);
  const Result level = eval(deck, {xc, yc, -0.5 * t}, 0.5001 * amin);
  ASSERT_EQ(level.touches.size(), 2u);
  EXPECT_EQ(level.touches[0].normal, (Vec3{1.0, 0.0, 0.0}));
  EXPECT_EQ(level.touches[1].normal, (Vec3{-1.0, 0.0, 0.0}));
}

TEST(PerforatedDeck, BackWall) {
  const PerforatedDeck deck(rect_design());
  const double r = 1.0 * kMm, t = deck.thickness();
  // On the feed-end bar (y < b_y / 2 = 1.5 mm) against the wall: top face and wall, a concave corner.
  const Result on = eval(deck, {3.0 * kMm, 0.8 * r, 0.9 * r}, r);
  ASSERT_EQ(on.touches.size(), 2u);
  const DeckTouch* wall = find(on, kBackWall);
  const DeckTouch* top = find(on, kTopFace);
  ASSERT_NE(wall, nullptr);
  ASSERT_NE(top, nullptr);
  EXPECT_EQ(wall->normal, (Vec3{0.0, 1.0, 0.0}));
  EXPECT_NEAR(wall->overlap, 0.2 * r, kTight * r);
  EXPECT_NEAR(top->overlap, 0.1 * r, kTight * r);
  // The wall goes on above and below the plate.
  const Result high = eval(deck, {3.0 * kMm, 0.5 * r, 10.0 * r}, r);
  ASSERT_EQ(high.touches.size(), 1u);
  EXPECT_EQ(high.touches[0].feature, kBackWall);
  const Result low = eval(deck, {3.0 * kMm, 0.5 * r, -t - 0.5 * r}, r);
  ASSERT_EQ(low.touches.size(), 2u);
  EXPECT_NE(find(low, kBottomFace), nullptr);
  EXPECT_NE(find(low, kBackWall), nullptr);
  // A big sphere in a first-row hole reaches the wall as well as the hole's rims.
  const Result big =
      eval(deck, {deck.hole_x0(2) + 2.0 * kMm, deck.hole_y0(0) + 0.3 * kMm, 0.5 * kMm}, 2.0 * kMm);
  EXPECT_NE(find(big, kBackWall), nullptr);
  EXPECT_NE(find(big, PerforatedDeck::wall_feature(2, PerforatedDeck::kWallMinusY)), nullptr);
  // Pushed behind the wall (never in a stable run), the plate still holds it up: no loss of the top touch.
  const Result behind = eval(deck, {3.0 * kMm, -0.1 * r, 0.9 * r}, r);
  EXPECT_NEAR(find(behind, kBackWall)->overlap, 1.1 * r, kTight * r);
  EXPECT_NEAR(find(behind, kTopFace)->overlap, 0.1 * r, kTight * r);
}

TEST(PerforatedDeck, DischargeEdge) {
  const PerforatedDeck deck(rect_design());
  const double r = 1.0 * kMm, t = deck.thickness(), l = deck.length();
  // Past the end, above the top: touches the top rim of the end face, normal at 45 degrees.
  const Result rim = eval(deck, {3.0 * kMm, l + 0.5 * r, 0.5 * r}, r);
  ASSERT_EQ(rim.touches.size(), 1u);
  EXPECT_EQ(rim.touches[0].feature, kDischargeEdge);
  EXPECT_NEAR(rim.touches[0].overlap, r - std::sqrt(0.5) * r, kTight * r);
  EXPECT_NEAR(rim.touches[0].normal.y, std::sqrt(0.5), kTight);
  EXPECT_NEAR(rim.touches[0].normal.z, std::sqrt(0.5), kTight);
  // Level with the plate: the end face, normal +y.
  const Result face = eval(deck, {3.0 * kMm, l + 0.6 * r, -0.5 * t}, r);
  ASSERT_EQ(face.touches.size(), 1u);
  EXPECT_EQ(face.touches[0].normal, (Vec3{0.0, 1.0, 0.0}));
  EXPECT_NEAR(face.touches[0].overlap, 0.4 * r, kTight * r);
  // Below: the bottom rim.
  const Result under = eval(deck, {3.0 * kMm, l + 0.5 * r, -t - 0.5 * r}, r);
  ASSERT_EQ(under.touches.size(), 1u);
  EXPECT_NEAR(under.touches[0].normal.z, -std::sqrt(0.5), kTight);
  // Sliding off the end over the top is continuous (top face just before, end rim just after).
  const Result before = eval(deck, {3.0 * kMm, l - 1e-12, 0.5 * r}, r);
  const Result after = eval(deck, {3.0 * kMm, l + 1e-12, 0.5 * r}, r);
  EXPECT_LT(norm(before.proxy - after.proxy), 1e-8 * hertz(r));
  EXPECT_TRUE(eval(deck, {3.0 * kMm, l + 1.01 * r, 0.0}, r).touches.empty());
}

TEST(PerforatedDeck, CentreExactlyOnEdgesGivesFiniteUnitNormals) {
  const PerforatedDeck deck(rect_design());
  const double r = 0.5 * kMm, t = deck.thickness();
  const double x0 = deck.hole_x0(1), x1 = x0 + 4.0 * kMm, y0 = deck.hole_y0(1), y1 = y0 + 6.0 * kMm;
  const double xm = x0 + 2.0 * kMm, ym = y0 + 3.0 * kMm;
  std::vector<Vec3> spots;
  for (double x : {x0, x1, xm, std::nextafter(x0, 1.0), std::nextafter(x1, 0.0)})
    for (double y : {y0, y1, ym, std::nextafter(y0, 1.0), std::nextafter(y1, 0.0)})
      for (double z :
           {0.0, -t, -0.5 * t, std::nextafter(0.0, 1.0), std::nextafter(-t, -1.0), -0.5 * t + 1e-19})
        spots.push_back({x, y, z});
  spots.push_back({xm, 0.0, 0.0});
  spots.push_back({xm, deck.length(), 0.0});
  spots.push_back({xm, std::nextafter(deck.length(), 1.0), -0.5 * t});
  for (const Vec3& c : spots) {
    const Result res = eval(deck, c, r);
    for (const DeckTouch& tch : res.touches) {
      ASSERT_TRUE(std::isfinite(tch.overlap)) << c.x << " " << c.y << " " << c.z;
      EXPECT_GT(tch.overlap, 0.0);
      EXPECT_NEAR(norm(tch.normal), 1.0, kTight) << c.x << " " << c.y << " " << c.z;
    }
  }
  // On the -x wall face itself: the face normal, overlap R.
  const Result on_face = eval(deck, {std::nextafter(x0, 1.0), ym, -0.5 * t}, r);
  ASSERT_EQ(on_face.touches.size(), 1u);
  EXPECT_NEAR(on_face.touches[0].normal.x, 1.0, kTight);
  EXPECT_NEAR(on_face.touches[0].overlap, r, kTight * r);
}

TEST(PerforatedDeck, FuzzBoundedOutputNoNaN) {
  for (const ScreenDesign& design : {rect_design(), square_design()}) {
    const PerforatedDeck deck(design);
    const double t = deck.thickness();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    constexpr int kGuard = 8;
    for (int k = 0; k < 100000; ++k) {
      // Radii from nothing to larger than the pitch; centres over the whole plate and a little beyond its
      // ends and the periodic range, at every height where something can touch.
      const double r = (k % 97 == 0) ? 0.0 : 8.0 * kMm * u(rng) * u(rng);
      const Vec3 c{(1.2 * u(rng) - 0.1) * deck.width(), (u(rng) * 1.2 - 0.1) * deck.length(),
                   -t - r + u(rng) * (t + 2.0 * r)};
      std::array<DeckTouch, kMaxDeckTouches + kGuard> buf;
      const DeckTouch sentinel{{7.0, 7.0, 7.0}, -7.0, -7};
      buf.fill(sentinel);
      const int n = deck.touches(c, r, buf.data());
      ASSERT_GE(n, 0);
      ASSERT_LE(n, kMaxDeckTouches);
      for (int g = n; g < kMaxDeckTouches + kGuard; ++g) ASSERT_EQ(buf[g].feature, -7) << "wrote past n";
      std::set<std::int64_t> features;
      for (int m = 0; m < n; ++m) {
        const DeckTouch& tch = buf[m];
        ASSERT_TRUE(std::isfinite(tch.overlap) && std::isfinite(tch.normal.x) &&
                    std::isfinite(tch.normal.y) && std::isfinite(tch.normal.z))
            << c.x << " " << c.y << " " << c.z << " r " << r;
        ASSERT_GT(tch.overlap, 0.0);
        // No touch is deeper than the sphere can reach into any feature (the back wall from y >= -0.1 L).
        ASSERT_LE(tch.overlap, r + t + 0.1 * deck.length());
        ASSERT_NEAR(norm(tch.normal), 1.0, kTight);
        ASSERT_TRUE(features.insert(tch.feature).second) << "feature touched twice";
      }
    }
    // Garbage in: no touches rather than NaN.
    std::array<DeckTouch, kMaxDeckTouches> buf;
    EXPECT_EQ(deck.touches({std::nan(""), 0.01, 0.0}, 1e-3, buf.data()), 0);
    EXPECT_EQ(deck.touches({0.01, 0.01, 0.0}, std::nan(""), buf.data()), 0);
    EXPECT_EQ(deck.touches({0.01, 0.01, 0.0}, -1e-3, buf.data()), 0);
    EXPECT_EQ(deck.touches({INFINITY, 0.01, 0.0}, 1e-3, buf.data()), 0);
  }
}

}  // namespace

namespace {

// The screen's outflow rule (PerforatedDeck::fate, shared by the simulation and the probe): passed only
// once the centre is more than one radius below the bottom face (it can no longer touch the plate),
// oversize only past the discharge end, on the deck everywhere else — also inside a hole column.
TEST(PerforatedDeckFate, PassesBelowTheBottomFaceAndLeavesPastTheEnd) {
  const auto d = rect_design();
  const PerforatedDeck deck(d);
  const double r = 0.5e-3, t = d.thickness, L = d.length;
  using Fate = PerforatedDeck::Fate;
  EXPECT_EQ(deck.fate({1e-3, 0.5 * L, -t - r + 1e-9}, r), Fate::kOnDeck);  // still touching the bottom face
  EXPECT_EQ(deck.fate({1e-3, 0.5 * L, -t - r - 1e-9}, r), Fate::kPassed);
  EXPECT_EQ(deck.fate({1e-3, L - 1e-9, 2 * r}, r), Fate::kOnDeck);
  EXPECT_EQ(deck.fate({1e-3, L + 1e-9, 2 * r}, r), Fate::kOversize);
  EXPECT_EQ(deck.fate({1e-3, L + 1e-3, -t - r - 1e-3}, r),
            Fate::kPassed);  // below the plane: it went through
  EXPECT_DOUBLE_EQ(deck.pass_level(r), -t - r);
}

// Gravity in the deck frame of a 15 deg incline: |g| = 9.81 m/s^2, down the deck along +Y by g sin 15,
// into it by g cos 15.
TEST(DeckFrameGravity, TiltsGravityByTheIncline) {
  const double th = 15.0 * M_PI / 180.0;
  const Vec3 g = sift::dem::deck_frame_gravity(th);
  EXPECT_DOUBLE_EQ(g.x, 0.0);
  EXPECT_NEAR(norm(g), 9.81, 1e-12);
  EXPECT_NEAR(g.y, 9.81 * std::sin(th), 1e-12);
  EXPECT_NEAR(g.z, -9.81 * std::cos(th), 1e-12);
  EXPECT_NEAR(sift::dem::deck_frame_gravity(0.0).y, 0.0, 1e-15);
}

// The hole touches() hands on (so that a screen's bookkeeping need not look it up again) is hole_at()'s
// for every centre within reach over the plate, and "not looked up" only where touches() did not look:
// out of reach, behind the back wall, past the discharge end. Random centres over the plate and beyond it.
TEST(PerforatedDeck, TouchesHandOnTheHoleThatHoleAtFinds) {
  for (const ScreenDesign& design : {rect_design(), square_design()}) {
    const PerforatedDeck deck(design);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int looked = 0, in_hole = 0;
    for (int k = 0; k < 20000; ++k) {
      const double r = 0.5 * kMm + 2.0 * kMm * u(rng);
      const Vec3 c{u(rng) * deck.width() * (1.0 - 1e-12), (1.2 * u(rng) - 0.1) * deck.length(),
                   -deck.thickness() - r + u(rng) * (deck.thickness() + 3.0 * r)};
      std::array<DeckTouch, kMaxDeckTouches> buf;
      std::int64_t hole = 12345;
      deck.touches(c, r, buf.data(), &hole);
      const bool over_plate = c.y >= 0.0 && c.y <= deck.length();
      if (deck.within_reach(c, r) && over_plate) {
        ASSERT_EQ(hole, deck.hole_at(c.x, c.y)) << c.x << " " << c.y << " " << c.z;
        ++looked;
        in_hole += hole >= 0;
      } else {
        ASSERT_EQ(hole, sift::dem::kHoleNotLooked) << c.x << " " << c.y << " " << c.z;
      }
    }
    EXPECT_GT(looked, 5000);  // both branches exercised, holes and plate
    EXPECT_GT(in_hole, 1000);
    EXPECT_GT(looked - in_hole, 1000);
  }
}

}  // namespace
