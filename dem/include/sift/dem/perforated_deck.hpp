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
  int touches(const Vec3& centre, double radius, DeckTouch* out) const;

  /// Index of the hole whose column contains (x, y) (x in [0, width)), or -1 over solid plate or off
  /// the plate. Hole indices are j * holes_x + i.
  std::int64_t hole_at(double x, double y) const;

  double width() const { return width_; }
  double length() const { return length_; }
  double thickness() const { return thickness_; }
  int holes_x() const { return nx_; }
  int holes_y() const { return ny_; }
  /// Lower-left corner of hole (i, j) in the deck plane.
  double hole_x0(int i) const { return 0.5 * bar_x_ + i * pitch_x_; }
  double hole_y0(int j) const { return 0.5 * bar_y_ + j * pitch_y_; }

 private:
  double ax_, ay_, bar_x_, bar_y_, pitch_x_, pitch_y_;
  double width_, length_, thickness_;
  int nx_, ny_;
};

}  // namespace sift::dem
