#pragma once
// MPI ranks for the commands that spread independent work over them (`sift study`). Built without MPI
// (the default, SIFT_MPI=OFF) there is one rank and every call is a no-op, so a command is written once.
// Only a command that calls ranks_init() joins MPI: the `sift simulate` children a study starts inherit
// the launcher's environment but never initialise MPI, so they stay ordinary processes.
#include <cstdint>
#include <memory>

#include "sift/dem/transport.hpp"

namespace sift::app {

struct Ranks {
  int rank = 0, size = 1;
  int local_size = 1;  // ranks on this machine (they share its cores)
};

/// Joins MPI when the build has it (MPI_Init), else the single rank.
Ranks ranks_init();
/// Whether a launcher (mpirun) started this process as one of several ranks: `sift simulate` joins MPI
/// only then, so that a plain run never initialises it.
bool launched_by_mpi();
/// Ends every rank at once (MPI_Abort) after a failure on one: the others would wait for it forever.
[[noreturn]] void ranks_abort(int code);
/// Sum over ranks of `value` (every rank gets it); a barrier besides.
std::int64_t ranks_sum(std::int64_t value);
/// Leaves MPI (MPI_Finalize) when ranks_init() joined it.
void ranks_finalize();

/// The engine's transport between the ranks of MPI_COMM_WORLD (one slab per rank), or null in a build
/// without MPI or on a single rank.
std::unique_ptr<dem::Transport> ranks_transport();

}  // namespace sift::app
