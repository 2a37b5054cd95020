// Harness (d3): a design-space file (core::parse_space, behind `sift explore`), paths resolved against a
// folder holding valid cases (fuzz_files.hpp). Accepted: candidates whose designs are finite and positive,
// each with a case text that loads as a valid case of that design.
#include <cstddef>
#include <cstdint>
#include <string>

#include "case_invariants.hpp"
#include "fuzz_common.hpp"
#include "fuzz_files.hpp"
#include "sift/io/case.hpp"
#include "sift/io/explore.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sift;
  using fuzz::require;
  const std::string text(reinterpret_cast<const char*>(data), size);
  core::ExploreSpace s;
  if (!fuzz::accepted([&] { s = core::parse_space(text, "fuzz.toml", fuzz::files_dir()); })) return 0;
  require(!s.model.empty(), "no model");
  require(s.budget_runs >= 0, "negative budget");
  require(fuzz::finite_positive(s.target_width_pp), "target width not > 0");
  fuzz::check_case(s.base, "explore.case");
  require(s.base.run.steady_from_s < s.base.run.end_time_s, "no steady window");
  require(std::isfinite(s.open_area) && s.open_area > 0 && s.open_area < 1, "open area outside (0, 1)");
  require(!s.candidates.empty() && s.candidates.size() <= 10000, "candidates: none or too many");
  for (const auto& c : s.candidates) {
    fuzz::check_design(c.design, c.name);
    require(c.design.bar_x > 0 && c.design.bar_y > 0, c.name + ": a bar <= 0");
    core::Case back;
    if (!fuzz::accepted([&] { back = core::parse_case(c.case_text, c.name); }))
      fuzz::fail(c.name + ": its case text does not load");
    fuzz::check_case(back, c.name);
  }
  return 0;
}
