#pragma once
// What an engine split over slabs needs of the parts it runs beside (docs/parallel.md): an exchange of
// bytes with two neighbours and three reductions. MPI provides it between ranks (mpi_transport.hpp, built
// with SIFT_MPI); the tests provide it between threads of one process, so the decomposition is tested
// in every build.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sift::dem {

class Transport {
 public:
  virtual ~Transport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Sends `out` to part `to` and receives `in` from part `from` (-1: no such part, nothing moves that
  /// way). Collective: every part calls it with the same direction at the same time.
  virtual void exchange(int to, const std::vector<std::byte>& out, int from, std::vector<std::byte>& in) = 0;
  /// Collective reductions over all parts.
  virtual bool any(bool local) = 0;
  virtual double max(double local) = 0;
  virtual std::int64_t sum(std::int64_t local) = 0;
};

}  // namespace sift::dem
