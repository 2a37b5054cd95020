#pragma once
// Child `sift` processes: how a study, an exploration and `optimize --verify` run their DEM (a child is
// exactly what a user would run by hand, a crash of one run does not take the caller with it, and the
// HDF5 library Debian ships is not thread-safe).
//
// The executable is the caller's to name: the command line passes itself (/proc/self/exe), a Python
// binding the installed `sift` binary; there is no default, so that a library caller never starts the
// wrong program (its own interpreter, say).
#include <sys/types.h>

#include <string>
#include <vector>

namespace sift::workflows {

/// Starts the `sift` binary at `executable` with `args` (its sub-command and options, without argv[0]),
/// stdout and stderr to `log` (appended, or truncated when `append` is false). The child does not join
/// an MPI job the caller belongs to. RuntimeFailure when it cannot start (or `executable` is empty).
pid_t spawn_sift(const std::string& executable, const std::vector<std::string>& args, const std::string& log,
                 bool append = true);

}  // namespace sift::workflows
