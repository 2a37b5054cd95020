// sift bench: particle-steps per second on the reference throughput case (the LAMMPS peer's case), or
// (--case) on the screen run of a case over a window of its bed: the real workload.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "commands.hpp"
#include "ranks.hpp"
#include "sift/core/cpu.hpp"
#include "sift/core/errors.hpp"
#include "sift/dem/bench_case.hpp"
#include "sift/dem/screen_simulation.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"
#include "sift/workflows/run_files.hpp"

namespace sift::app {
namespace {

struct BenchFlags {
  dem::BenchOptions o;
  std::string deck = "flat";
  bool json = false;
  // --case: the screen run of this case, timed from from_s (default: its steady_from_s) for window_s.
  std::string case_path;
  std::optional<double> from_s;
  double window_s = 0.05;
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

// What the case bench measured.
struct CaseBenchResult {
  double particle_steps_per_s = 0, wall_time_s = 0, setup_time_s = 0, mean_particles = 0;
  std::int64_t steps = 0, neighbor_builds = 0, prunings = 0;
};

// A run file the bench made for itself goes, with what its writer and its lock put beside it.
struct ScratchRunFile {
  std::string path;
  bool active = true;  // false: not the bench's own file, kept
  explicit ScratchRunFile(std::string p, bool own = true) : path(std::move(p)), active(own) {}
  ScratchRunFile(const ScratchRunFile&) = delete;
  ScratchRunFile& operator=(const ScratchRunFile&) = delete;
  ~ScratchRunFile() {
    if (!active) return;
    core::remove_run_file(path);
    std::error_code ec;
    std::filesystem::remove(path + ".lock", ec);
  }
};

// The bed at `from` s in run file `state` (the --state-file, or a scratch file): reused when the file's last
// checkpoint is there, run on from an earlier checkpoint, or simulated from t = 0 when there is no file.
void prepare_bed(const core::Case& c, const std::string& state, double from, int threads, bool tty) {
  const double dt = c.run.time_step_s;
  std::unique_ptr<core::RunFileWriter> out;
  std::vector<std::byte> blob;
  double t = 0;
  if (std::filesystem::exists(state)) {
    out = core::RunFileWriter::resume(state);
    if (!workflows::started_with(*out, c, state))
      throw core::InputError("--state-file", state, "a run file of the case given by --case (it differs)");
    std::int64_t step = 0;
    blob = out->last_checkpoint(&step, &t);
    if (std::abs(t - from) <= 0.5 * dt) return;  // the bed is there already
    if (t > from)
      throw core::InputError("--from-s", std::to_string(from),
                             "at least the state file's last checkpoint, t = " + std::to_string(t) +
                                 " s (or another --state-file)");
  } else {
    out = std::make_unique<core::RunFileWriter>(state, c, c.run.seed, dt);
  }
  dem::ScreenSimulation sim(c, threads, c.run.seed);
  if (!blob.empty()) sim.load(blob);
  if (tty) std::fprintf(stderr, "sift bench: making the bed of the case, t = %.3f -> %.3f s\n", t, from);
  auto last = std::chrono::steady_clock::now();
  sim.run_to(from, out.get(), [&](const dem::Progress& p) {
    if (!tty || std::chrono::steady_clock::now() - last < std::chrono::seconds(1)) return;
    last = std::chrono::steady_clock::now();
    std::fprintf(stderr, "\rt = %.3f / %.3f s | on deck %zu   ", p.time_s, p.end_time_s, p.on_deck);
  });
  out->finish();  // run_to's last checkpoint is at `from`
  if (tty) std::fprintf(stderr, "\n");
}

// Times the screen run from the bed at `from` for `window` s, on a copy of the state file (which stays
// at `from` for the next bench). The clock stops with the last step: a run's checkpoints come every
// checkpoint_every_s and are timed when the window spans one, but the one every run_to writes at its
// end would weigh on a short window as a long run never feels it.
CaseBenchResult time_window(const core::Case& c, const std::string& state, double from, double window,
                            int threads) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path copy = fs::path(state).parent_path() / (".bench-" + std::to_string(getpid()) + ".h5");
  const ScratchRunFile removed{copy.string()};  // declared before the writer: removed after it has closed
  fs::copy_file(state, copy, fs::copy_options::overwrite_existing);
  auto out = core::RunFileWriter::resume(copy.string());
  std::int64_t step = 0;
  double t = 0;
  const auto blob = out->last_checkpoint(&step, &t);
  dem::ScreenSimulation sim(c, threads, c.run.seed);
  sim.load(blob);
  const double end = from + window;
  const auto start = std::chrono::steady_clock::now();
  auto stop = start;
  sim.run_to(end, out.get(), [&](const dem::Progress& p) {
    if (p.time_s >= end - 0.5 * c.run.time_step_s) stop = std::chrono::steady_clock::now();
  });
  CaseBenchResult r;
  r.wall_time_s = std::chrono::duration<double>(stop - start).count();
  r.setup_time_s = std::chrono::duration<double>(start - t0).count();
  r.steps = sim.engine().step_count() - step;
  const auto particle_steps = static_cast<double>(sim.particle_steps());
  r.particle_steps_per_s = particle_steps / std::max(1e-9, r.wall_time_s);
  r.mean_particles = particle_steps / static_cast<double>(std::max<std::int64_t>(1, r.steps));
  r.neighbor_builds = static_cast<std::int64_t>(sim.engine().neighbor_builds());
  r.prunings = sim.engine().prunings();
  return r;
}

void run_case(BenchFlags& f) {
  if (launched_by_mpi())
    throw core::InputError("--case", f.case_path,
                           "a bench on one process (time a decomposed screen with "
                           "sift simulate under mpirun)");
  const core::Case c = core::load_case(f.case_path);
  const double dt = c.run.time_step_s;
  const double from = f.from_s.value_or(c.run.steady_from_s);
  if (!(from >= 0 && from <= 1e6)) throw core::InputError("--from-s", std::to_string(from), "[0, 1e6] s");
  if (!(f.window_s >= dt && f.window_s <= 1e3))
    throw core::InputError("--window-s", std::to_string(f.window_s),
                           "[" + std::to_string(dt) + ", 1000] s (at least one time step)");
  const int threads = f.o.threads > 0 ? f.o.threads : core::default_threads();
  namespace fs = std::filesystem;
  // Without a state file the bed is made in a scratch file and thrown away: every bench pays for it.
  const bool scratch = f.o.state_file.empty();
  const std::string state =
      scratch ? (fs::temp_directory_path() / ("sift-bench-" + std::to_string(getpid()) + ".h5")).string()
              : f.o.state_file;
  const ScratchRunFile cleanup{state, scratch};
  workflows::lock_run_file(state, "--state-file");
  const bool tty = isatty(2) != 0;
  if (scratch && tty && from > 0)
    std::fprintf(stderr, "sift bench: no --state-file, so the bed is simulated up to t = %.3f s first\n",
                 from);
  prepare_bed(c, state, from, threads, tty);
  const CaseBenchResult r = time_window(c, state, from, f.window_s, threads);
  nlohmann::json j;
  j["particle_steps_per_s"] = r.particle_steps_per_s;
  j["particles"] = r.mean_particles;  // mean live spheres over the window's steps
  j["steps"] = r.steps;
  j["threads"] = threads;
  j["time_step_s"] = dt;
  j["wall_time_s"] = r.wall_time_s;
  j["setup_time_s"] = r.setup_time_s;
  j["neighbor_builds"] = r.neighbor_builds;
  j["prunings"] = r.prunings;
  j["peak_memory_bytes"] = peak_memory_bytes();
  j["case"] = f.case_path;
  j["deck"] = c.design.name;
  j["from_s"] = from;
  j["window_s"] = f.window_s;
  // What a run of this case costs per simulated second at this bed: a study's plan (its full run, from an
  // empty deck, costs less per second until the bed has formed).
  j["wall_s_per_simulated_s"] = r.wall_time_s / f.window_s;
  if (f.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s: the screen run over t = %.3f .. %.3f s on %d thread(s), %.0f spheres on the deck\n",
              f.case_path.c_str(), from, from + f.window_s, threads, r.mean_particles);
  std::printf("  %.4g particle-steps/s  (%.3g s timed, %lld steps, %lld neighbour builds)\n",
              r.particle_steps_per_s, r.wall_time_s, static_cast<long long>(r.steps),
              static_cast<long long>(r.neighbor_builds));
  std::printf("  %.3g s of wall time per simulated second at this bed; peak memory %.1f MB\n",
              r.wall_time_s / f.window_s, static_cast<double>(peak_memory_bytes()) / 1e6);
}

void run(BenchFlags& f) {
  if (!f.case_path.empty()) {
    run_case(f);
    return;
  }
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
  auto* with_case = c->add_option("--case", f->case_path,
                                  "time the screen run of this case file instead (the real workload; "
                                  "--state-file then keeps the case's bed as a run file)");
  c->add_option("--from-s", f->from_s, "--case: start of the timed window (s; default: run.steady_from_s)")
      ->needs(with_case);
  c->add_option("--window-s", f->window_s, "--case: length of the timed window (s, default 0.05)")
      ->needs(with_case);
  for (const char* flag : {"--particles", "--steps", "--deck", "--settle-s", "--warm-s", "--prune-interval"})
    with_case->excludes(c->get_option(flag));
  c->callback([f] { run(*f); });
}

}  // namespace sift::app
