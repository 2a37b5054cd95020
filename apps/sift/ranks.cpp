#include "ranks.hpp"

#include <cstdlib>
#include <string>

#ifdef SIFT_WITH_MPI
#include <mpi.h>
#endif

namespace sift::app {

Ranks ranks_init() {
  Ranks r;
#ifdef SIFT_WITH_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &r.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &r.size);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, r.rank, MPI_INFO_NULL, &local);
  MPI_Comm_size(local, &r.local_size);
  MPI_Comm_free(&local);
#endif
  return r;
}

std::int64_t ranks_sum(std::int64_t value) {
#ifdef SIFT_WITH_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) {
    long long in = value, out = 0;
    MPI_Allreduce(&in, &out, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    return out;
  }
#endif
  return value;
}

void ranks_finalize() {
#ifdef SIFT_WITH_MPI
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (initialized && !finalized) MPI_Finalize();
#endif
}

}  // namespace sift::app
