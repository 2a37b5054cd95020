#pragma once
// What the programs that write run files share. One writer per run file: `sift simulate`, a study's runs
// and `sift bench --case` take an exclusive lock on RUN.lock before they open RUN (a second writer would
// interleave two histories in it; the lock goes with the process, so a killed writer releases it). And a
// run file continues only the case it was started with (another case would silently mix two runs).
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sift/core/case.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"

namespace sift::workflows {

/// Locks `run_file` for this process (held until it exits, or until the returned descriptor is closed);
/// `flag` names the option that gave the path. A command holds it for its whole life and ignores the
/// descriptor; a caller that writes several run files in one long-lived process (the Python package's
/// simulate) closes it when its run ends, since a second lock of the same file from the same process is
/// refused like any other writer's.
inline int lock_run_file(const std::string& run_file, const std::string& flag) {
  const std::string lock_path = run_file + ".lock";
  const int fd = open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) throw core::InputError(flag, run_file, "a path in a writable directory");
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    close(fd);
    throw core::InputError(flag, run_file, "a run file no other sift process is writing (it is locked)");
  }
  return fd;
}

/// Whether the run file `w` (read from `path`) was started with case `c`: the same case text.
inline bool started_with(const core::RunFileWriter& w, const core::Case& c, const std::string& path) {
  return core::parse_case(w.case_toml(), path + ":/parameters/case_toml").source_text == c.source_text;
}

/// A run file opened for writing a case: a new one, or one resumed at its last checkpoint.
struct OpenedRun {
  std::unique_ptr<core::RunFileWriter> writer;
  std::vector<std::byte> state;  // the last checkpoint's engine state; empty for a new run
  double time_s = 0;             // of that checkpoint
  bool existing = false;         // the writer continues a file that was there (resume asked for)
};

/// Opens `output` (locked by the caller) for case `c`, as `sift simulate` and the Python package's
/// simulate both do: with `resume` and an existing file, its last checkpoint, refused with an InputError
/// on `--resume` naming `case_origin` when the file was started with another case; otherwise a new file.
inline OpenedRun open_run_file(const core::Case& c, const std::string& output, bool resume,
                               const std::string& case_origin) {
  OpenedRun r;
  if (resume && access(output.c_str(), F_OK) == 0) {
    r.writer = core::RunFileWriter::resume(output);
    r.existing = true;
    if (!started_with(*r.writer, c, output))
      throw core::InputError("--resume", case_origin, "the case the run file was started with (it differs)");
    std::int64_t step = 0;
    r.state = r.writer->last_checkpoint(&step, &r.time_s);
  } else {
    r.writer = std::make_unique<core::RunFileWriter>(output, c, c.run.seed, c.run.time_step_s);
  }
  return r;
}

/// The overrides `sift simulate` takes on the command line (--end-time, --seed), checked as it checks
/// them, applied to a loaded case.
inline void override_run(core::Case& c, std::optional<double> end_time, std::optional<std::uint64_t> seed) {
  if (end_time) {
    if (!(*end_time > 0 && *end_time <= 1e6))
      throw core::InputError("--end-time", std::to_string(*end_time), "(0, 1e6] s");
    c.run.end_time_s = *end_time;
  }
  if (seed) c.run.seed = *seed;
}

}  // namespace sift::workflows
