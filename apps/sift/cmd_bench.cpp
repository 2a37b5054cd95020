// sift bench: particle-steps per second on the reference throughput case (the LAMMPS peer's case).
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "ranks.hpp"
#include "sift/core/errors.hpp"
#include "sift/dem/bench_case.hpp"

namespace sift::app {
namespace {

struct BenchFlags {
  dem::BenchOptions o;
  std::string deck = "flat";
  bool json = false;
};

/// Peak resident memory of this process (VmHWM), bytes.
long peak_memory_bytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      long kb = 0;
      in >> kb;
      return kb * 1024;
    }
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

void run(BenchFlags& f) {
  if (f.o.particles < 6 || f.o.particles > 50'000'000)
    throw core::InputError("--particles", std::to_string(f.o.particles), "[6, 50000000]");
  if (f.o.steps < 1 || f.o.steps > 1'000'000'000)
    throw core::InputError("--steps", std::to_string(f.o.steps), "[1, 1e9]");
  if (f.o.threads < 1 || f.o.threads > 1024)
    throw core::InputError("--threads", std::to_string(f.o.threads), "[1, 1024]");
  if (f.o.prune_interval < 0 || f.o.prune_interval > 1'000'000)
    throw core::InputError("--prune-interval", std::to_string(f.o.prune_interval), "[0, 1000000]");
  f.o.apertures = f.deck == "apertures";
  // Under mpirun every rank runs one slab of the bed (a build with SIFT_MPI; docs/parallel.md).
  const Ranks ranks = ranks_init();
  const auto transport = ranks_transport();
  f.o.transport = transport.get();
  const auto r = dem::run_bench(f.o, isatty(2) && ranks.rank == 0);
  const long peak = peak_memory_bytes();
  const auto peak_total = static_cast<long>(transport ? transport->sum(peak) : peak);
  ranks_finalize();
  if (ranks.rank != 0) return;
  nlohmann::json j;
  j["particle_steps_per_s"] = r.particle_steps_per_s;
  j["contacts_per_particle"] = r.contacts_per_particle;
  j["contacts_per_particle_min"] = r.contacts_per_particle_min;
  j["contacts_per_particle_max"] = r.contacts_per_particle_max;
  j["peak_memory_bytes"] = peak_total;  // of all ranks together
  j["ranks"] = r.parts;
  j["ghosts_per_particle"] = r.ghosts_per_particle;
  j["ghost_bytes_per_step_per_rank"] = r.refresh_bytes_per_step;
  j["engine_memory_bytes_per_particle"] =
      static_cast<double>(r.engine_memory_bytes) / static_cast<double>(r.particles);
  j["threads"] = r.threads;
  j["time_step_s"] = r.time_step_s;
  j["particles"] = r.particles;
  j["steps"] = r.steps;
  j["wall_time_s"] = r.wall_time_s;
  j["setup_time_s"] = r.setup_time_s;
  j["neighbor_builds"] = r.neighbor_builds;
  j["prunings"] = r.prunings;
  j["neighbors_per_particle"] = r.neighbors_per_particle;
  j["damping_s"] = r.damping_s;
  j["deck"] = f.deck;
  if (f.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%lld particles x %lld steps on %d thread(s), %s deck\n", static_cast<long long>(r.particles),
              static_cast<long long>(r.steps), r.threads, f.deck.c_str());
  std::printf("  %.4g particle-steps/s  (%.3g s timed, %.3g s settle + warm-up)\n", r.particle_steps_per_s,
              r.wall_time_s, r.setup_time_s);
  std::printf(
      "  %.3g contacts per particle (%.3g .. %.3g), %.3g neighbours per particle, %lld neighbour builds, "
      "%lld prunings\n",
      r.contacts_per_particle, r.contacts_per_particle_min, r.contacts_per_particle_max,
      r.neighbors_per_particle, static_cast<long long>(r.neighbor_builds),
      static_cast<long long>(r.prunings));
  if (r.parts > 1)
    std::printf(
        "  %d ranks (slabs along Y): %.3g ghosts per particle, %.3g kB of ghosts sent per step per rank\n",
        r.parts, r.ghosts_per_particle, r.refresh_bytes_per_step / 1e3);
  std::printf("  peak memory %.1f MB, engine %.0f B per particle\n", peak_total / 1e6,
              static_cast<double>(r.engine_memory_bytes) / static_cast<double>(r.particles));
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto f = std::make_shared<BenchFlags>();
  auto* c = app.add_subcommand("bench", "Particle-steps per second on the reference vibrating-bed case");
  c->add_option("--particles", f->o.particles, "number of spheres (default 19980, the peer case)");
  c->add_option("--steps", f->o.steps, "timed steps (default 50000 = one 20 Hz cycle at 1e-6 s)");
  c->add_option("--threads", f->o.threads, "OpenMP threads");
  c->add_option("--deck", f->deck, "flat or apertures")->check(CLI::IsMember({"flat", "apertures"}));
  c->add_option("--settle-s", f->o.settle_time, "settling time before vibration (s)");
  c->add_option("--warm-s", f->o.warm_time, "vibration warm-up before timing (s)");
  c->add_option("--state-file", f->o.state_file, "reuse (or store) the settled, warmed bed in this file");
  c->add_option("--prune-interval", f->o.prune_interval,
                "steps a pruned pair list should serve (0: test every Verlet pair every step, as LAMMPS "
                "does); changes no result");
  c->add_flag("--json", f->json, "print one JSON document");
  c->callback([f] { run(*f); });
}

}  // namespace sift::app
