#pragma once
// A perforated plate: thickness t, top face z = 0, bottom face z = -t, with a periodic lattice of
// rectangular holes a_x x a_y between bars b_x, b_y; X periodic over the deck width, the plate spanning
// y in [0, L]; a back wall (plane y = 0, solid at y < 0) at the feed end; the discharge end open.
//
// Contact is analytic and O(1): from the centre's (x, y) the deck finds the one hole whose column it is
// in (or none), and resolves the sphere against the top/bottom faces, the four walls of that hole with
// their rim edges and corners, the back wall and the discharge edge. Each touching feature gives one
// DeckTouch, so there is never a double force where two features meet, and the force is continuous when a
// sphere slides from the face over a rim edge.
#include <cstdint>

#include "sift/core/screen_design.hpp"
#include "sift/dem/deck_touch.hpp"

namespace sift::dem {

class PerforatedDeck {
 public:
  explicit PerforatedDeck(const core::ScreenDesign& design);

  /// Touches of a sphere (centre in the deck frame, x already wrapped into [0, width)). Returns how many
  /// were written to `out` (at most kMaxDeckTouches).
  ///
  /// Where the sphere reaches past a hole corner into the bar crossing, the two walls meeting there see
  /// the same piece of plate: their overlaps are then reduced (the shared corner's Hertz term xi^{3/2} is
  /// split between them) so that the pair never pushes harder than the plate would without the hole, and
  /// the force is continuous as the centre crosses into the hole column near a corner. A touch's overlap
  /// is then the effective xi_n of that share. Holes count along Y only if they end strictly before L (a
  /// bar of positive width closes the plate). A centre behind the back wall (y < 0) sees the plate as if
  /// it went on into the wall; one past the discharge end (y > L) sees only the discharge edge.
  /// `hole`, when given, receives hole_at(centre.x, centre.y) where the touches were found by looking
  /// that hole up (the deck pass hands it to a screen's bookkeeping, which would look it up again), else
  /// kHoleNotLooked.
  int touches(const Vec3& centre, double radius, DeckTouch* out, std::int64_t* hole = nullptr) const {
    if (hole) *hole = kHoleNotLooked;
    return within_reach(centre, radius) ? touches_near(centre, radius, out, hole) : 0;
  }

  /// Whether a sphere here can touch the deck at all (false: touches() finds nothing). Most of a bed is
  /// higher than one radius above the top face, where nothing can touch it (every plate point has z <= 0,
  /// the back wall needs y < R, the discharge edge y > L). Without branches (| of the three tests): the
  /// deck pass asks it for every sphere at every step, and in a thin bed the answer is a coin toss.
  bool within_reach(const Vec3& centre, double radius) const {
    return (centre.z < radius) | (centre.y < radius) | (centre.y > length_);
  }

  /// Index of the hole whose column contains (x, y) (x in [0, width)), or -1 over solid plate or off
  /// the plate. Hole indices are j * holes_x + i.
  std::int64_t hole_at(double x, double y) const;

  /// Where a sphere with centre `centre` (deck frame) stands with this deck: through it once the centre
  /// is more than one radius below the bottom face (it can no longer touch the plate), over the
  /// discharge end once the centre is past y = L, else still on it. The one rule of the screen simulation
  /// and the passage probe (docs/physics.md, "Attempts and outflow").
  enum class Fate { kOnDeck, kPassed, kOversize };
  Fate fate(const Vec3& centre, double radius) const {
    if (centre.z < pass_level(radius)) return Fate::kPassed;
    if (centre.y > length_) return Fate::kOversize;
    return Fate::kOnDeck;
  }

  /// The centre height below which a sphere of `radius` has passed (fate()).
  double pass_level(double radius) const { return -thickness_ - radius; }

  double width() const { return width_; }
  double length() const { return length_; }
  double thickness() const { return thickness_; }
  int holes_x() const { return nx_; }
  int holes_y() const { return ny_; }
  /// Lower-left corner of hole (i, j) in the deck plane.
  double hole_x0(int i) const { return 0.5 * bar_x_ + i * pitch_x_; }
  double hole_y0(int j) const { return 0.5 * bar_y_ + j * pitch_y_; }
  double aperture_x() const { return ax_; }
  double aperture_y() const { return ay_; }

  /// The four walls of a hole, named by the side of the hole they bound. Each wall is the solid half-slab
  /// beyond that side (e.g. kWallMinusX = {x <= hole_x0(i), -t <= z <= 0}), so its face, its top and
  /// bottom rim edges and its share of the hole's corners are one feature.
  enum HoleWall : int { kWallMinusX = 0, kWallPlusX = 1, kWallMinusY = 2, kWallPlusY = 3 };
  /// Feature key of one wall of hole `hole` (= j * holes_x + i), as written to DeckTouch::feature.
  static constexpr std::int64_t wall_feature(std::int64_t hole, int wall) {
    return kFirstHoleFeature + 4 * hole + wall;
  }

 private:
  // touches() within reach
  int touches_near(const Vec3& centre, double radius, DeckTouch* out, std::int64_t* looked_up) const;
  double ax_, ay_, bar_x_, bar_y_, pitch_x_, pitch_y_;
  double width_, length_, thickness_;
  int nx_, ny_;
  double inv_pitch_x_, inv_pitch_y_;  // the hot-path lookup multiplies rather than divides

  /// Finds the hole whose (open) column contains (x, y); x in [0, width]. False over solid or off the
  /// plate. Shared by hole_at() and touches() so that both classify a point identically.
  bool locate(double x, double y, int& i, int& j) const;
};

}  // namespace sift::dem
