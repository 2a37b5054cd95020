#pragma once
// A study (`sift study STUDY.toml -o DIR`): run a set of DEM cases (each a `sift simulate` child process),
// resume whatever a kill interrupted, then analyse them together: attempt summaries, one measured-data CSV
// of every design's passings, fits of every model with leave-one-design-out, and the report.
//
// Runs are child processes rather than threads: the HDF5 library Debian ships is not thread-safe, a
// crash of one run must not take the study with it, and a child is exactly what a user would run by hand
// (`sift simulate ... --resume`), so a study's run file is an ordinary run file.
//
// What DIR holds: runs/NAME.h5 and runs/NAME.log (the runs), summaries/NAME.json (a finished run's
// statistics, sift/workflows/run_json.hpp), wall_s.json (the wall time of each run over every session),
// study.csv, fits/MODEL.json, fits/summary.json, report.html and study.json.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "sift/workflows/log.hpp"

namespace sift::workflows {

/// This process among the processes that share a study (MPI ranks, in the command line): run i of the
/// study belongs to rank i mod size, and the ranks on one machine share its cores.
struct StudyRank {
  int rank = 0, size = 1;
  int local_size = 1;  // ranks on this machine
};

/// How the processes of a study meet. The library needs no MPI: the command line passes its MPI ranks
/// (apps/sift/ranks.hpp), and an empty function is the single process (join: rank 0 of 1; sum: the value
/// itself; leave: nothing).
struct StudyRanks {
  std::function<StudyRank()> join;                // once, after the options are checked
  std::function<std::int64_t(std::int64_t)> sum;  // over every rank (each waits for the others' runs)
  std::function<void()> leave;                    // at the end, and before the error of failed runs
};

struct StudyOptions {
  std::string study_path;       // the study file (TOML)
  std::string dir;              // the output folder
  int concurrent = -1;          // runs at once; negative: the study file's (0 or above 1024: InputError)
  bool no_run = false;          // start no run: analyse the finished ones
  double poll_s = 30;           // seconds between progress lines
  std::string sift_executable;  // the `sift` binary the runs are children of (sift/workflows/child.hpp)
  std::string gnuplot;          // the report's gnuplot; empty: report::ReportOptions' default
  StudyRanks ranks;
  LogSink log;  // progress lines; empty: stderr
};

/// What the analysis wrote (on the rank that analysed; the others' `analysed` is false).
struct StudyOutcome {
  bool analysed = false;
  std::string dir;
  std::size_t runs = 0;    // finished runs analysed
  std::size_t models = 0;  // models fitted (or tried)
};

/// Runs every unfinished run (resuming interrupted ones), then analyses the finished runs and writes DIR's
/// files. core::InputError for a bad study file or option; core::RuntimeFailure when a run failed (a rerun
/// of the same study resumes it) or no run is finished.
StudyOutcome run_study(const StudyOptions& options);

}  // namespace sift::workflows
