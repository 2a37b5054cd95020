// sift simulate: the full DEM of a screen case, written to an HDF5 run file, resumable after a kill.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "commands.hpp"
#include "ranks.hpp"
#include "sift/core/cpu.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/screen_simulation.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"
#include "sift/workflows/run_files.hpp"

namespace sift::app {
namespace {

struct SimulateOptions {
  std::string case_path, output;
  int threads = 0;  // 0: core::default_threads(), one per idle core
  std::optional<std::uint64_t> seed;
  std::optional<double> end_time;
  bool resume = false;
  bool quiet = false;
};

void simulate(const SimulateOptions& o, core::Case c, dem::Transport* transport) {
  const bool root = !transport || transport->rank() == 0;
  const int ranks = transport ? transport->size() : 1;
  // Part 0 alone writes the run file (one writer per file, sift/workflows/run_files.hpp).
  std::unique_ptr<core::RunFileWriter> out;
  std::vector<std::byte> state;
  bool resuming = false;
  if (root) {
    workflows::lock_run_file(o.output, "-o");
    auto opened = workflows::open_run_file(c, o.output, o.resume, o.case_path);
    out = std::move(opened.writer);
    state = std::move(opened.state);
    resuming = !state.empty();
    const double t = opened.time_s;
    if (opened.existing) {
      // A run its stop rule ended is finished: run_to() makes only its closing writes again.
      if (resuming && out->stopped_by_rule())
        std::fprintf(stderr,
                     "sift simulate: %s was ended by its stop rule (run.stop_when_ci_pp) at t = %.4f s; "
                     "not continued\n",
                     o.output.c_str(), t);
      else
        std::fprintf(stderr, "sift simulate: resuming %s at t = %.4f s\n", o.output.c_str(), t);
    }
  }
  if (transport) resuming = transport->any(resuming);  // part 0's decision, on every part
  dem::ScreenSimulation sim(c, o.threads, c.run.seed, transport);
  if (resuming) sim.load(state);  // part 0's bytes reach the others inside

  const bool tty = root && isatty(2) && !o.quiet;
  const auto wall0 = std::chrono::steady_clock::now();
  const double t0 = sim.time();
  auto last = wall0;
  auto progress = [&](const dem::Progress& p) {
    if (!tty) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(500) && p.time_s < p.end_time_s) return;
    last = now;
    const double wall = std::chrono::duration<double>(now - wall0).count();
    const double done = (p.time_s - t0) / std::max(1e-12, p.end_time_s - t0);
    const double eta = done > 0 ? wall * (1 - done) / done : 0;
    std::fprintf(stderr,
                 "\rt = %.3f / %.3f s | on deck %zu | passed %lld | oversize %lld | fed %lld | ETA %.0f s   ",
                 p.time_s, p.end_time_s, p.on_deck, static_cast<long long>(p.passed),
                 static_cast<long long>(p.oversize), static_cast<long long>(p.fed), eta);
  };
  sim.run_to(c.run.end_time_s, out.get(), progress);
  if (out) out->finish();
  if (tty) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const auto steps = static_cast<double>(sim.particle_steps());
  const double imbalance = sim.load_imbalance();
  if (!root) return;
  std::fprintf(
      stderr,
      "sift simulate: %s written (%.3f s simulated in %.1f s wall, %d threads, %.3g particle-steps/s)\n",
      o.output.c_str(), sim.time(), wall, o.threads * ranks, steps / wall);
  if (sim.stopped_by_rule()) {
    const dem::StopVerdict& v = sim.last_stop_verdict();
    std::fprintf(stderr,
                 "sift simulate: stopped by run.stop_when_ci_pp = %g at t = %.4f s of %.4f s: widest 95 %% "
                 "half-width of %% passing %.3g pp (%.4g mm, of %d passable classes), outflow / feed %.3f\n",
                 c.run.stop.ci_half_width_pp, sim.time(), c.run.end_time_s, v.widest_half_width_pp,
                 core::units::to_mm(v.widest_diameter), v.passable_classes, v.outflow_to_feed);
  }
  // The slot ranges ran on fewer OS threads when that measured faster (a busy machine): say how often.
  const dem::ThreadPacer& pacer = sim.engine().pacer();
  if (o.threads > 1 && pacer.steps_on_all() < pacer.steps())
    std::fprintf(stderr, "sift simulate: %.1f %% of the steps ran on fewer than %d threads (busy cores)\n",
                 100.0 * static_cast<double>(pacer.steps() - pacer.steps_on_all()) /
                     static_cast<double>(std::max<std::int64_t>(1, pacer.steps())),
                 o.threads);
  if (ranks > 1) {
    std::string edges;
    const auto b = sim.slab_bounds();
    for (std::size_t k = 1; k + 1 < b.size(); ++k)
      edges += (k > 1 ? ", " : "") + std::to_string(std::lround(b[k] * 1e3));
    std::fprintf(
        stderr,
        "sift simulate: %d ranks x %d threads; slab edges at %s mm; work of the busiest rank / mean %.3f\n",
        ranks, o.threads, edges.c_str(), imbalance);
  }
}

void run(SimulateOptions o) {
  if (o.threads < 0 || o.threads > 1024)
    throw core::InputError("--threads", std::to_string(o.threads), "[1, 1024], or 0 for one per idle core");
  core::Case c = core::load_case(o.case_path);
  workflows::override_run(c, o.end_time, o.seed);
  if (!launched_by_mpi()) {
    if (o.threads == 0) o.threads = core::default_threads();
    simulate(o, c, nullptr);
    return;
  }
  // One screen over the ranks of `mpirun` (docs/parallel.md): a failure on one rank ends them all, the
  // run file keeping its last checkpoint.
  const Ranks ranks = ranks_init();
  if (o.threads == 0) o.threads = std::max(1, core::default_threads() / ranks.local_size);
  const auto transport = ranks_transport();
  int code = 0;
  try {
    simulate(o, c, transport.get());
  } catch (const core::InputError& e) {
    std::fprintf(stderr, "sift: error: %s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sift: failure (rank %d of %d): %s\n", ranks.rank, ranks.size, e.what());
    code = 1;
  }
  if (code != 0 && ranks.size > 1) ranks_abort(code);
  ranks_finalize();
  if (code != 0) std::exit(code);
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  auto* c = app.add_subcommand("simulate", "Run the DEM of a screen case into an HDF5 run file");
  c->add_option("case", o->case_path, "case file (TOML)")->required();
  c->add_option("-o,--output", o->output, "run file to write (HDF5)")->required();
  c->add_option("--threads", o->threads,
                "OpenMP threads (results are bit-identical for a given count; default: one per idle core)");
  c->add_option("--seed", o->seed, "random seed (overrides run.seed)");
  c->add_option("--end-time", o->end_time, "simulated time to reach (s; overrides run.end_time_s)");
  c->add_flag("--resume", o->resume, "continue the run file from its last checkpoint");
  c->add_flag("--quiet", o->quiet, "no progress line");
  c->callback([o] { run(*o); });
}

}  // namespace sift::app
