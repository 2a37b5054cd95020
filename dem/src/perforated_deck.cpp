#include "sift/dem/perforated_deck.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sift/core/errors.hpp"

namespace sift::dem {

namespace {

// The Hertz force proxy xi^{3/2}. Overlapping wall contacts are blended in this quantity because the elastic
// normal force is proportional to it: the blended touches then give the blended force exactly.
inline double hertz(double overlap) {
  return overlap * std::sqrt(overlap);
}

void require(bool ok, const char* field, double value, const char* allowed) {
  if (!ok) throw core::InputError(field, std::to_string(value), allowed);
}

}  // namespace

PerforatedDeck::PerforatedDeck(const core::ScreenDesign& design)
    : ax_(design.aperture_x),
      ay_(design.aperture_y),
      bar_x_(design.bar_x),
      bar_y_(design.bar_y),
      pitch_x_(design.pitch_x()),
      pitch_y_(design.pitch_y()),
      width_(design.width),
      length_(design.length),
      thickness_(design.thickness),
      nx_(0),
      ny_(0),
      inv_pitch_x_(1.0 / pitch_x_),
      inv_pitch_y_(1.0 / pitch_y_) {
  require(ax_ > 0, "deck.aperture_x", ax_, "> 0");
  require(ay_ > 0, "deck.aperture_y", ay_, "> 0");
  // A zero bar would make two holes share a wall of no thickness, which the half-slab wall model (each wall
  // is solid all the way to the next hole) cannot represent.
  require(bar_x_ > 0, "deck.bar_x", bar_x_, "> 0");
  require(bar_y_ > 0, "deck.bar_y", bar_y_, "> 0");
  require(thickness_ > 0, "deck.thickness", thickness_, "> 0");
  require(length_ > 0, "deck.length", length_, "> 0");
  // The same allowance for mm rounding as the whole-pitch check below: one pitch of 4.2 + 5.55 mm sums to
  // an ulp more than a width given as 9.75 mm.
  require(width_ >= pitch_x_ * (1 - 1e-6), "deck.width", width_, ">= one pitch a_x + b_x");
  const double pitches = width_ / pitch_x_;
  require(pitches < 1e9, "deck.width", width_, "at most 1e9 pitches");  // hole indices are int
  nx_ = static_cast<int>(std::lround(pitches));
  // The X wrap is only seamless when the width is a whole number of pitches; 1e-6 relative allows for the
  // rounding of widths given in mm.
  require(std::abs(pitches - nx_) <= 1e-6 * pitches, "deck.width", width_,
          "a whole number of pitches a_x + b_x (see core::periodic_width)");

  // Holes that end strictly before L, so the plate is closed by an end bar of positive width (a hole reaching
  // L would be a slot open to the discharge whose far wall does not exist). The tolerance keeps a hole that
  // ends at L only through rounding out.
  const double end_tol = 1e-9 * pitch_y_;
  auto fits = [&](int j) { return hole_y0(j) + ay_ < length_ - end_tol; };
  // A plate "without ends" (length 1e9 m, as the periodic bench bed uses) has more rows than an int holds:
  // such a plate is cut at kMaxRows rows (over 2e9 pitches, i.e. thousands of km), solid beyond.
  constexpr int kMaxRows = std::numeric_limits<int>::max() - 1;
  const double rows = std::floor(length_ / pitch_y_);
  if (rows >= kMaxRows) {
    ny_ = kMaxRows;
  } else {
    ny_ = std::max(0, static_cast<int>(rows) - 1);
    while (ny_ > 0 && !fits(ny_ - 1)) --ny_;
    while (fits(ny_)) ++ny_;
  }
}

bool PerforatedDeck::locate(double x, double y, int& i, int& j) const {
  // Cells start at a hole's low edge, so a floor() one off near a cell boundary (the reciprocal pitch rounds)
  // only moves the point to the neighbouring cell's bar side, where the bounds test below calls it solid:
  // at worst a point within an ulp of a rim is taken as plate, where both branches of touches() agree.
  const double fi = std::floor((x - 0.5 * bar_x_) * inv_pitch_x_);
  const double fj = std::floor((y - 0.5 * bar_y_) * inv_pitch_y_);
  if (!(fi >= 0.0 && fi < nx_ && fj >= 0.0 && fj < ny_)) return false;
  i = static_cast<int>(fi);
  j = static_cast<int>(fj);
  // Open bounds: the hole's rim belongs to the plate. On the rim both branches of touches() agree.
  const double u = x - hole_x0(i);
  const double v = y - hole_y0(j);
  return u > 0.0 && u < ax_ && v > 0.0 && v < ay_;
}

std::int64_t PerforatedDeck::hole_at(double x, double y) const {
  int i = 0, j = 0;
  if (!locate(x, y, i, j)) return -1;
  return static_cast<std::int64_t>(j) * nx_ + i;
}

int PerforatedDeck::touches_near(const Vec3& centre, double radius, DeckTouch* out,
                                 std::int64_t* looked_up) const {
  // A non-finite input would reach floor() -> int conversions (undefined behaviour) and make NaN normals.
  if (!(radius > 0.0) || !std::isfinite(centre.x + centre.y + centre.z + radius)) return 0;
  double x = centre.x;
  // Callers wrap; this only guards against a centre a rounding step outside [0, width).
  if (x < 0.0 || x >= width_) x -= width_ * std::floor(x / width_);
  const double y = centre.y;
  const double z = centre.z;
  const double t = thickness_;
  const double r2 = radius * radius;
  int n = 0;

  // Back wall: the plane y = 0, solid behind it at every height. It meets the plate at a concave corner, so
  // a sphere in that corner rightly gets two touches (wall and plate), as against a floor and a wall.
  if (y < radius) out[n++] = {{0.0, 1.0, 0.0}, radius - y, kBackWall};

  // Vertical offset from the slab z in [-t, 0]: shared by every feature below, whose regions all span it.
  const double ez = z > 0.0 ? z : (z < -t ? z + t : 0.0);
  const double ez2 = ez * ez;

  if (y > length_) {
    // Off the discharge end the nearest plate is its end: the region {y <= L, -t <= z <= 0}, closest point
    // (x, L, clamp(z)). Its face (beside the plate), rim edges (above or below) are one feature.
    const double dy = y - length_;
    const double d2 = dy * dy + ez2;
    if (d2 < r2) {
      const double d = std::sqrt(d2);
      const Vec3 normal = d > 0.0 ? Vec3{0.0, dy / d, ez / d} : Vec3{0.0, 1.0, 0.0};
      out[n++] = {normal, radius - d, kDischargeEdge};
    }
    return n;
  }

  int i = 0, j = 0;
  const bool in_hole = y >= 0.0 && locate(x, y, i, j);
  // hole_at(centre.x, y) exactly, when it was looked up at the centre as given (not wrapped above).
  if (looked_up && y >= 0.0 && x == centre.x)
    *looked_up = in_hole ? static_cast<std::int64_t>(j) * nx_ + i : -1;
  if (!in_hole) {
    // Over solid plate the nearest solid point is straight above or below (every other plate point is
    // farther in z alone). A centre inside the plate (overlap > R, never reached in a stable run) is pushed
    // out through the nearer of the two faces. Behind the back wall (y < 0) the plate is taken to go on
    // into the wall, so the top-face touch does not drop out there.
    if (z >= -0.5 * t) {
      if (z < radius) out[n++] = {{0.0, 0.0, 1.0}, radius - z, kTopFace};
    } else {
      const double overlap = radius - (-t - z);
      if (overlap > 0.0) out[n++] = {{0.0, 0.0, -1.0}, overlap, kBottomFace};
    }
    return n;
  }

  // In the column of hole (i, j) the nearby plate is the union of its four walls, each the half-slab beyond
  // one side. s[w] is the centre's distance to wall w's plane; wall w's closest point is the centre moved by
  // s[w] onto that plane and clamped into z in [-t, 0]: the wall face, or the top/bottom rim edge.
  const double x0 = hole_x0(i);
  const double y0 = hole_y0(j);
  const double s[4] = {x - x0, x0 + ax_ - x, y - y0, y0 + ay_ - y};
  double s2[4], d2[4];
  bool any = false;
  for (int w = 0; w < 4; ++w) {
    s2[w] = s[w] * s[w];
    d2[w] = s2[w] + ez2;
    any = any || d2[w] < r2;
  }
  if (!any) return n;  // the common case of a sphere passing through the middle of a hole

  double d[4], f[4], reduce[4] = {0.0, 0.0, 0.0, 0.0};
  for (int w = 0; w < 4; ++w) {
    d[w] = d2[w] < r2 ? std::sqrt(d2[w]) : radius;
    f[w] = hertz(radius - d[w]);
  }

  // Corners. An X wall a and a Y wall b overlap in the bar-crossing block beyond the hole corner. If the
  // sphere does not reach that block the two touches are separate contacts (a sphere seated in a hole, or
  // wedged in a corner below the rim) and both count in full. If it does, the two overlap regions share the
  // block and would count it twice: near the top corner both rims are at about the sphere's height, so two
  // full touches would double the force the plate gives just outside the column. Inclusion-exclusion removes
  // the block's own term hertz(R - d_corner) once; it is split between the walls with weight
  // s_a^2 / (s_a^2 + s_b^2) for wall a, so that at the column boundary s_a = 0 the wall whose closest point
  // coincides with the corner's (b) loses all of it and vanishes, and the total equals the plain top-face
  // touch outside: continuous. Since the block lies inside both walls, its term is at most either wall's, so
  // one corner can never drive a wall negative; with one corner the pair's total is at most the flat plate's
  // (the proxy is convex in the squared horizontal offset).
  static constexpr int kCornerA[4] = {0, 0, 1, 1};
  static constexpr int kCornerB[4] = {2, 3, 2, 3};
  for (int c = 0; c < 4; ++c) {
    const int a = kCornerA[c], b = kCornerB[c];
    const double c2 = s2[a] + s2[b] + ez2;
    if (c2 >= r2) continue;
    const double fc = hertz(radius - std::sqrt(c2));
    const double sum = s2[a] + s2[b];
    // On the corner line itself all three normals coincide, so any split gives the same force.
    const double wa = sum > 0.0 ? s2[a] / sum : 0.5;
    reduce[a] += wa * fc;
    reduce[b] += (1.0 - wa) * fc;
  }

  // Outward face normals of the walls (into the hole), used as the direction components of the closest-point
  // offset and as the normal when the centre sits exactly on a wall face.
  static constexpr double kDirX[4] = {1.0, -1.0, 0.0, 0.0};
  static constexpr double kDirY[4] = {0.0, 0.0, 1.0, -1.0};
  // Share of each wall after the corners. One corner can never drive a wall negative (its block lies inside
  // both walls, so its term is at most either wall's); two corners on one wall can, and are clamped.
  double share[4];
  double total = 0.0;
  for (int w = 0; w < 4; ++w) {
    share[w] = f[w] > 0.0 ? std::max(0.0, f[w] - reduce[w]) : 0.0;
    total += share[w];
  }
  // Cap: a plate with a hole never pushes harder than the same plate without it, hertz(R - |e_z|). With at
  // most one corner per wall the blend above already keeps to it; a footprint wider than half the aperture
  // (two corners on a wall: overlaps of order a^2 / 8R, far outside Hertz's range) would otherwise exceed it
  // by up to ~1.5x. The uniform scale min(1, cap / total) is continuous, so it adds no force jump.
  const double cap = hertz(radius - std::abs(ez));
  const double scale = total > cap ? cap / total : 1.0;

  const std::int64_t hole = static_cast<std::int64_t>(j) * nx_ + i;
  for (int w = 0; w < 4; ++w) {
    if (!(share[w] > 0.0)) continue;
    // Untouched walls keep their geometric overlap exactly; blended ones invert hertz() on their share.
    const double kept = share[w] * scale;
    const double overlap = (reduce[w] == 0.0 && scale == 1.0) ? radius - d[w] : std::cbrt(kept * kept);
    if (!(overlap > 0.0)) continue;
    const double inv = d[w] > 0.0 ? 1.0 / d[w] : 0.0;
    const Vec3 normal = d[w] > 0.0 ? Vec3{kDirX[w] * s[w] * inv, kDirY[w] * s[w] * inv, ez * inv}
                                   : Vec3{kDirX[w], kDirY[w], 0.0};
    out[n++] = {normal, overlap, wall_feature(hole, w)};
  }
  return n;
}

}  // namespace sift::dem
