#pragma once
// The throughput case of `sift bench`, the same as the LAMMPS peer (shared/peers/lammps): polydisperse
// spheres (equal numbers of 1.5, 2.0, 2.5, 3.0, 4.0, 5.0 mm, 2500 kg/m^3, Y = 1e7 Pa, sigma = 0.29,
// mu_s = 0.3, mu_r = 0.002, restitution about 0.5) on a floor 65 mm wide (12 lattice sites of 65/12 mm),
// periodic in X and Y, 15 lattice layers deep; settled under vertical gravity, then vibrated at 20 Hz,
// 1 mm normal to the floor, gravity tilted 15 deg. Timed over whole vibration cycles, because the cost of
// a step swings about threefold within a cycle (bed in flight, then impact).
#include <cstdint>
#include <string>

#include "sift/dem/transport.hpp"

namespace sift::dem {

struct BenchOptions {
  std::int64_t particles = 19980;
  std::int64_t steps = 50000;  // timed steps at time_step (50,000 x 1e-6 s = one 20 Hz cycle)
  int threads = 1;
  bool apertures = false;       // a perforated floor (1.4 mm square holes, 1.1 mm bars) instead of a plate
  double time_step = 1e-6;      // s, timed phase
  double settle_time = 0.2;     // s at settle_step (vertical gravity, floor at rest)
  double warm_time = 0.25;      // s at settle_step (five cycles of vibration)
  double settle_step = 5e-6;    // s
  double untimed_steps = 2000;  // at time_step before timing, as the peer does
  std::string state_file;       // if set: reuse the settled, warmed bed stored there (or store it)
  int prune_interval = 16;      // EngineConfig::prune_interval in the timed phase (0: no pruned list)
  // Several parts (MPI ranks): each settles and warms the whole bed (or loads it), keeps the spheres of
  // its slab of equal length along Y and runs the timed phase decomposed (slab_decomposition.hpp).
  Transport* transport = nullptr;
};

struct BenchResult {
  double particle_steps_per_s = 0;
  double contacts_per_particle = 0;  // (2 x pairs + deck contacts) / N, mean over the timed phase
  double contacts_per_particle_min = 0, contacts_per_particle_max = 0;
  double wall_time_s = 0;   // timed phase
  double setup_time_s = 0;  // settle + warm-up
  std::int64_t particles = 0, steps = 0;
  int threads = 0;
  double time_step_s = 0;
  double damping_s = 0;               // gamma_n giving the restitution of the case
  std::int64_t neighbor_builds = 0;   // during the timed phase
  std::int64_t prunings = 0;          // of the pruned pair list, during the timed phase
  double neighbors_per_particle = 0;  // half-list entries per sphere at the end
  std::size_t engine_memory_bytes = 0;
  int parts = 1;                      // slabs (MPI ranks) of the timed phase
  double ghosts_per_particle = 0;     // ghosts over own spheres, all parts, at the end
  double refresh_bytes_per_step = 0;  // ghost traffic sent per step per part, mean over parts, at the end
};

BenchResult run_bench(const BenchOptions& o, bool progress);

}  // namespace sift::dem
