#pragma once
// Shared by the libFuzzer harnesses (fuzz/README in docs/testing.md, "Fuzzing"). The contract every
// harness checks: a parser returns normally or throws core::InputError naming a field, a value and what is
// allowed; anything else (another exception, a crash, a sanitizer report, a hang, or an accepted result
// that breaks an invariant) aborts through __builtin_trap so that libFuzzer records the input.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "sift/core/errors.hpp"

namespace sift::fuzz {

[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "sift fuzz: contract broken: %s\n", what.c_str());
  std::fflush(stderr);
  __builtin_trap();
}

/// An invariant of an accepted result.
inline void require(bool ok, const std::string& what) {
  if (!ok) fail("accepted, but " + what);
}

inline bool finite_positive(double x) {
  return std::isfinite(x) && x > 0;
}
inline bool finite_non_negative(double x) {
  return std::isfinite(x) && x >= 0;
}

/// Runs `parse` under the contract: true when it returned (the caller then checks its result), false for
/// an InputError with a field, value and allowed range; anything else traps. SIFT_FUZZ_VERBOSE=1 in the
/// environment prints each InputError (to see why a seed is refused).
template <class F>
bool accepted(F&& parse) {
  try {
    parse();
    return true;
  } catch (const core::InputError& e) {
    if (e.field().empty() || e.value().empty() || e.allowed().empty())
      fail(std::string("InputError without field, value or allowed range: ") + e.what());
    static const bool verbose = std::getenv("SIFT_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "sift fuzz: InputError: %s\n", e.what());
    return false;
  } catch (const std::exception& e) {
    fail(std::string("exception other than InputError: ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    fail("a non-std exception");
  }
}

}  // namespace sift::fuzz
