#pragma once
// Child `sift` processes: how a study, an exploration and `optimize --verify` run their DEM (a child is
// exactly what a user would run by hand, a crash of one run does not take the caller with it, and the
// HDF5 library Debian ships is not thread-safe).
#include <sys/types.h>

#include <string>
#include <vector>

namespace sift::app {

/// Starts this same binary with `args` (its sub-command and options, without argv[0]), stdout and stderr
/// to `log` (appended, or truncated when `append` is false). RuntimeFailure when it cannot start.
pid_t spawn_sift(const std::vector<std::string>& args, const std::string& log, bool append = true);

}  // namespace sift::app
