// Harness (d2): a goal file (core::parse_goal, behind `sift optimize`), paths resolved against a folder
// holding valid cases and a fit file (fuzz_files.hpp). Accepted: the target inside the case's classes, an
// aperture box that is not empty after min_bar_mm, and at its corners designs with finite positive sizes
// whose bars meet min_bar_mm.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "case_invariants.hpp"
#include "fuzz_common.hpp"
#include "fuzz_files.hpp"
#include "sift/io/goal.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sift;
  using fuzz::require;
  const std::string text(reinterpret_cast<const char*>(data), size);
  core::Goal g;
  if (!fuzz::accepted([&] { g = core::parse_goal(text, "fuzz.toml", fuzz::files_dir()); })) return 0;
  fuzz::check_case(g.base, "goal.case");
  const auto& classes = g.base.feed.classes;
  if (g.target == core::GoalTarget::kD50) {
    require(g.d50 > classes.front().diameter && g.d50 < classes.back().diameter, "d50 outside the classes");
  } else {
    require(g.undersize_classes >= 1 && g.undersize_classes <= classes.size(), "no undersize classes");
    require(g.near_class < classes.size() && g.near_size == classes[g.near_class].diameter, "near size");
    require(g.max_misplaced >= 0 && g.max_misplaced < 1, "max misplaced outside [0, 1)");
  }
  require(std::isfinite(g.open_area) && g.open_area > 0 && g.open_area < 1, "open area outside (0, 1)");
  require(fuzz::finite_non_negative(g.min_bar), "min bar not >= 0");
  core::FeasibleBox box;
  if (!fuzz::accepted([&] { box = core::feasible_box(g); }))
    fuzz::fail("parse_goal accepted a goal whose feasible_box throws");
  require(box.x_free || box.y_free, "nothing to search");
  for (const auto* r : {&box.x, &box.y})
    require(fuzz::finite_positive(r->lo) && r->lo <= r->hi && std::isfinite(r->hi),
            "aperture box not positive");
  for (double ax : {box.x.lo, box.x.hi})
    for (double ay : {box.y.lo, box.y.hi}) {
      const auto d = core::goal_design(g, ax, ay);
      fuzz::check_design(d, "goal design");
      require(d.bar_x > 0 && d.bar_y > 0, "a goal design with a bar <= 0");
      require(d.bar_x >= g.min_bar * (1 - 1e-9) && d.bar_y >= g.min_bar * (1 - 1e-9), "a bar below min_bar");
      const auto f = core::goal_feed(g, d);
      require(fuzz::finite_non_negative(f.mass_rate_kg_s), "goal feed rate not >= 0");
    }
  return 0;
}
