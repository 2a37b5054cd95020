// sift study STUDY.toml -o DIR: run a set of DEM cases (each a `sift simulate` child process), resume
// whatever a kill interrupted, then analyse them together (sift/workflows/study.hpp). This file parses the
// flags, passes this binary and its MPI ranks to the workflow, and prints what it wrote.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "commands.hpp"
#include "ranks.hpp"
#include "sift/workflows/study.hpp"

namespace sift::app {
namespace {

void study(workflows::StudyOptions o) {
  o.sift_executable = "/proc/self/exe";  // the runs are children of this same binary
  if (const char* g = std::getenv("SIFT_GNUPLOT"); g && *g) o.gnuplot = g;
  // Over MPI ranks (a build with SIFT_MPI and a launch by mpirun), each rank runs its share of the runs.
  o.ranks.join = [] {
    const Ranks r = ranks_init();
    return workflows::StudyRank{r.rank, r.size, r.local_size};
  };
  o.ranks.sum = [](std::int64_t v) { return ranks_sum(v); };
  o.ranks.leave = [] { ranks_finalize(); };
  const workflows::StudyOutcome out = workflows::run_study(o);
  if (out.analysed)
    std::printf(
        "wrote %s/study.json, study.csv, bed.csv, summaries/, fits/, report.html (%zu runs, %zu models)\n",
        out.dir.c_str(), out.runs, out.models);
}

}  // namespace

void add_study_command(CLI::App& app) {
  auto o = std::make_shared<workflows::StudyOptions>();
  auto* c = app.add_subcommand("study", "Run a set of DEM cases (resumable) and analyse them together");
  c->add_option("study", o->study_path, "study file (TOML)")->required();
  c->add_option("-o,--output", o->dir, "output folder")->required();
  c->add_option("--concurrent", o->concurrent, "runs at once (overrides study.concurrent_runs)");
  c->add_flag("--no-run", o->no_run, "start no run: analyse the finished ones");
  c->add_option("--progress-every", o->poll_s, "seconds between progress lines (default 30)");
  c->callback([o] { study(*o); });
}

}  // namespace sift::app
