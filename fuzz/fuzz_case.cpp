// Harness (a): a case file (TOML) as a user writes or copies it, through core::parse_case, the function
// behind load_case and every command that takes a case (simulate, predict, study, goal, space files).
#include <cstddef>
#include <cstdint>
#include <string>

#include "case_invariants.hpp"
#include "fuzz_common.hpp"
#include "sift/io/case.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sift::core::Case c;
  if (!sift::fuzz::accepted([&] { c = sift::core::parse_case(text, "fuzz.toml"); })) return 0;
  sift::fuzz::check_case(c);
  sift::fuzz::require(c.source_text == text, "source_text is not the text read");
  return 0;
}
