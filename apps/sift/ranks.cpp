#include "ranks.hpp"

#include <cstdlib>
#include <limits>
#include <string>

#include "sift/core/errors.hpp"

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

bool launched_by_mpi() {
#ifdef SIFT_WITH_MPI
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
#endif
  return false;
}

void ranks_abort(int code) {
#ifdef SIFT_WITH_MPI
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (initialized && !finalized) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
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

#ifdef SIFT_WITH_MPI
namespace {
// MPI_Sendrecv for the exchanges (sizes first, so a receiver needs no probe), MPI_Allreduce for the rest.
class MpiTransport : public dem::Transport {
 public:
  MpiTransport() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void exchange(int to, const std::vector<std::byte>& out, int from, std::vector<std::byte>& in) override {
    const int dest = to < 0 ? MPI_PROC_NULL : to, source = from < 0 ? MPI_PROC_NULL : from;
    if (out.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw core::RuntimeFailure("MPI exchange of " + std::to_string(out.size()) +
                                 " bytes: over 2 GB in one message");
    unsigned long long n_out = out.size(), n_in = 0;
    MPI_Sendrecv(&n_out, 1, MPI_UNSIGNED_LONG_LONG, dest, 1, &n_in, 1, MPI_UNSIGNED_LONG_LONG, source, 1,
                 MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    in.resize(source == MPI_PROC_NULL ? 0 : n_in);
    MPI_Sendrecv(out.data(), static_cast<int>(n_out), MPI_BYTE, dest, 2, in.data(),
                 static_cast<int>(in.size()), MPI_BYTE, source, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  bool any(bool local) override {
    int v = local ? 1 : 0, r = 0;
    MPI_Allreduce(&v, &r, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return r != 0;
  }
  double max(double local) override {
    double r = 0;
    MPI_Allreduce(&local, &r, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    return r;
  }
  std::int64_t sum(std::int64_t local) override {
    long long v = local, r = 0;
    MPI_Allreduce(&v, &r, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    return r;
  }

 private:
  int rank_ = 0, size_ = 1;
};
}  // namespace
#endif

std::unique_ptr<dem::Transport> ranks_transport() {
#ifdef SIFT_WITH_MPI
  int initialized = 0, size = 1;
  MPI_Initialized(&initialized);
  if (initialized) MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (initialized && size > 1) return std::make_unique<MpiTransport>();
#endif
  return nullptr;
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
