#pragma once
// The tiny study of the study tests (single process and MPI): the tiny square deck with two seeds and a
// 7 mm slot along the flow.
#include <string>

#include "tiny_case.hpp"

namespace sift::testing {

inline std::string slot_case() {
  std::string s = kTinyCase;
  auto put = [&](const std::string& from, const std::string& to) {
    s.replace(s.find(from), from.size(), to);
  };
  put("name = \"tiny\"", "name = \"tiny-ay7\"");
  put("aperture_y_mm = 3.5", "aperture_y_mm = 7");
  put("bar_y_mm = 3.0", "bar_y_mm = 6.0");
  put("length_mm = 52", "length_mm = 65");
  return s;
}

constexpr const char* kStudy = R"([study]
name = "tiny-study"
concurrent_runs = 2
threads_per_run = 1
models = ["geometric-constant", "shape-constant"]

[[runs]]
case = "tiny.toml"
seeds = [7, 8]

[[runs]]
case = "slot.toml"
)";

}  // namespace sift::testing
