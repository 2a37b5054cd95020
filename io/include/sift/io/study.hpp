#pragma once
// A study: a set of DEM runs (case files, each with one or more seeds) that `sift study` runs, resumes
// and analyses together (docs/user-guide.md, "Studies"). The file format:
//
//   [study]
//   name = "aperture-shape"
//   concurrent_runs = 0    # runs at once; 0 = as many as the machine has cores
//   threads_per_run = 0    # engine threads of each run; 0 = the cores left to each run
//   models = []            # the process models fitted; empty = every model of the registry
//
//   [[runs]]
//   case = "../cases/base.toml"   # relative to the study file
//   seeds = [1, 2]                # optional; default: the case's run.seed
//
// Runs start in the order of the file. Only the first run of each case file enters the fits (one data set per
// design, so that leaving one design out leaves it out whole); the others give the seed-to-seed spread.
#include <cstdint>
#include <string>
#include <vector>

#include "sift/core/case.hpp"

namespace sift::core {

struct StudyRun {
  std::string case_path;  // as resolved (relative to the study file's folder)
  Case config;
  std::uint64_t seed = 0;
  bool first_seed = true;  // the first run of its case file in the study: the one fitted
  std::string name;        // "<case file stem>-seed<seed>": the run file's and summary's stem
};

struct Study {
  std::string name;
  int concurrent_runs = 0;
  int threads_per_run = 0;
  std::vector<std::string> models;
  std::vector<StudyRun> runs;
};

Study parse_study(const std::string& toml_text, const std::string& origin, const std::string& base_dir);
Study load_study(const std::string& path);

}  // namespace sift::core
