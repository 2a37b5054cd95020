#pragma once
// What the programs that write run files share. One writer per run file: `sift simulate`, a study's runs
// and `sift bench --case` take an exclusive lock on RUN.lock before they open RUN (a second writer would
// interleave two histories in it; the lock goes with the process, so a killed writer releases it). And a
// run file continues only the case it was started with (another case would silently mix two runs).
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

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

}  // namespace sift::workflows
