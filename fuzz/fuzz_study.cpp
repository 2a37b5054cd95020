// Harness (d1): a study file (core::parse_study, behind `sift study`), its case paths resolved against a
// folder holding valid cases (fuzz_files.hpp). Accepted: at least one run, each with a valid case and a
// name of its own.
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "case_invariants.hpp"
#include "fuzz_common.hpp"
#include "fuzz_files.hpp"
#include "sift/io/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using sift::fuzz::require;
  const std::string text(reinterpret_cast<const char*>(data), size);
  sift::core::Study s;
  if (!sift::fuzz::accepted([&] { s = sift::core::parse_study(text, "fuzz.toml", sift::fuzz::files_dir()); }))
    return 0;
  require(!s.name.empty(), "a study without a name");
  require(s.concurrent_runs >= 0 && s.threads_per_run >= 0, "negative concurrency");
  require(!s.runs.empty(), "no runs");
  std::set<std::string> names;
  for (const auto& r : s.runs) {
    require(names.insert(r.name).second, "two runs named " + r.name);
    sift::fuzz::check_case(r.config, "run " + r.name);
  }
  require(s.runs.front().first_seed, "the first run is not its case's first");
  return 0;
}
