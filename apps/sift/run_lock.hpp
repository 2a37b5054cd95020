#pragma once
// One writer per run file: `sift simulate`, a study's runs and `sift bench --case` take an exclusive lock
// on RUN.lock before they open RUN. A second writer would interleave two histories in it; the lock goes
// with the process, so a killed writer releases it.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

#include "sift/core/errors.hpp"

namespace sift::app {

/// Locks `run_file` for this process (held until it exits); `flag` names the option that gave the path.
inline void lock_run_file(const std::string& run_file, const std::string& flag) {
  const std::string lock_path = run_file + ".lock";
  const int fd = open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) throw core::InputError(flag, run_file, "a path in a writable directory");
  if (flock(fd, LOCK_EX | LOCK_NB) != 0)
    throw core::InputError(flag, run_file, "a run file no other sift process is writing (it is locked)");
}

}  // namespace sift::app
