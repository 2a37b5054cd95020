#pragma once
// The vocabulary of attempt histories and hazards, shared by the run-file statistics, the passage probe
// and the reports (the functions that make them are in attempt_stats.hpp).
#include <cstdint>

namespace sift::core {

/// One particle's attempt history, the unit of the life table and of the clustered intervals: how many
/// closed attempts it made and whether the last of them passed. A particle that did not pass is
/// right-censored after `attempts` failures (it left as oversize, was stopped, or was still on the deck
/// when the window ended): it says "no pass in the first `attempts`", nothing about later ones.
struct AttemptHistory {
  std::int32_t attempts = 0;
  bool passed = false;
};

/// One row of a life table of attempts (see life_table()).
struct HazardRow {
  std::int32_t attempt = 0;        // k
  std::int64_t at_risk = 0;        // particles with >= k attempts
  std::int64_t passes = 0;         // particles that passed at attempt k
  double hazard = 0;               // passes / at_risk
  double ci_low = 0, ci_high = 1;  // 95 % Wilson interval (one trial per particle at risk: no clustering)
};
}  // namespace sift::core
