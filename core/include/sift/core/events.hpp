#pragma once
// The microscopic record of a run: one row per attempt, one per particle that leaves the deck, one per
// particle fed. These are plain rows (HDF5 compound types in /events/*): the DEM appends them, core
// turns them into statistics, and nothing downstream needs the DEM.
#include <cstdint>

namespace sift::core {

enum class AttemptOutcome : std::uint8_t {
  kFailure = 0,
  kPass = 1,
  kOpen = 2 /* still in progress at the end */
};
enum class OutflowKind : std::uint8_t { kUndersize = 0, kOversize = 1 };
/// How an attempt began (docs/physics.md, "Attempts and outflow"): the particle's lowest point reached the
/// deck's top plane from above (a landing), or it reached the column of a new hole while still on the deck
/// (a crossing: sliding or rolling on). kUnknown: a run file written before the two were told apart.
enum class AttemptKind : std::uint8_t { kLanding = 0, kCrossing = 1, kUnknown = 2 };

/// One approach of a particle to the deck (docs/physics.md, "Attempts and outflow"): begins when its lowest
/// point reaches the deck's top plane, ends when it passes or separates by more than a small gap.
struct AttemptEvent {
  double time_s = 0;           // when the attempt began
  std::uint64_t particle = 0;  // id, unique over the run
  std::int32_t size_class = 0;
  double x = 0, y = 0, z = 0;       // centre at the start of the attempt, deck frame, m
  double normal_speed = 0;          // approach speed along -Z in the deck frame, m/s (> 0 towards the deck)
  double tangential_speed = 0;      // speed in the deck plane, deck frame, m/s
  std::int32_t attempt_number = 0;  // 1 for a particle's first attempt
  AttemptOutcome outcome = AttemptOutcome::kFailure;
  AttemptKind kind = AttemptKind::kUnknown;
};

/// A particle that left the system: through an aperture (undersize) or over the discharge end (oversize).
struct OutflowEvent {
  double time_s = 0;
  std::uint64_t particle = 0;
  std::int32_t size_class = 0;
  double y = 0;  // along-deck position where it left, m
  double mass_kg = 0;
  double fed_time_s = 0;      // when it was fed (residence time = time_s - fed_time_s)
  std::int32_t attempts = 0;  // attempts it made, the successful one included
  OutflowKind kind = OutflowKind::kUndersize;
};

/// A particle entering the deck.
struct FeedEvent {
  double time_s = 0;
  std::uint64_t particle = 0;
  std::int32_t size_class = 0;
  double y = 0;  // along-deck position where it was released, m
  double mass_kg = 0;
};

}  // namespace sift::core
