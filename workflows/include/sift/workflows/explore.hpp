#pragma once
// An exploration (`sift explore SPACE.toml -o DIR`): active learning over a design space. Each round fits
// the space's model to every data set so far, predicts every candidate design with its 95 % bands, and
// runs the DEM (a `sift simulate` child, as a study runs them) at the candidate whose band of % passing is
// the widest over its classes, until that width is below the target or the budget of runs is spent.
//
// DIR/rounds.json records every round as it happens, so that the same call continues a killed
// exploration: rounds done are not redone, a half-done run resumes (`--resume`), a finished one is read.
// Besides it DIR holds cases/rNN-NAME.toml, runs/rNN-NAME.h5 and .log, and summaries/rNN-NAME.json.
#include <nlohmann/json.hpp>
#include <string>

#include "sift/workflows/log.hpp"

namespace sift::workflows {

struct ExploreOptions {
  std::string space_path;  // the design space file (TOML)
  std::string dir;         // the output folder
  int threads = 0;     // engine threads of each DEM run; 0: one per idle core (a resumed run keeps its own)
  double poll_s = 30;  // seconds between progress lines during a run
  std::string sift_executable;  // the `sift` binary the runs are children of (sift/workflows/child.hpp)
  LogSink log;                  // progress lines; empty: stderr
};

/// Runs the exploration to its stop (target, budget, or every candidate with data) and returns the
/// document DIR/rounds.json holds (what `sift explore --json` prints). core::InputError for a bad space
/// file or option, or a DIR holding an exploration of another space; core::RuntimeFailure when a run
/// fails (the same call resumes it).
nlohmann::json run_explore(const ExploreOptions& options);

}  // namespace sift::workflows
