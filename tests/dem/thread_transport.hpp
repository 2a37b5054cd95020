#pragma once
// A Transport (sift/dem/transport.hpp) between threads of one process: the parts of a decomposed engine run
// as threads in the tests, so the decomposition is tested in builds without MPI. Messages go through one
// FIFO mailbox per ordered pair of parts; reductions meet at a barrier.
#include <barrier>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <vector>

#include "sift/dem/transport.hpp"

namespace sift::test {

class ThreadHub {
 public:
  explicit ThreadHub(int parts) : parts_(parts), boxes_(parts * parts), values_(parts), sync_(parts) {}
  int parts() const { return parts_; }

  void send(int from, int to, std::vector<std::byte> bytes) {
    Box& b = boxes_[from * parts_ + to];
    {
      std::lock_guard lock(b.m);
      b.queue.push_back(std::move(bytes));
    }
    b.cv.notify_all();
  }
  std::vector<std::byte> receive(int from, int to) {
    Box& b = boxes_[from * parts_ + to];
    std::unique_lock lock(b.m);
    b.cv.wait(lock, [&] { return !b.queue.empty(); });
    auto bytes = std::move(b.queue.front());
    b.queue.pop_front();
    return bytes;
  }
  /// Every part's value, once all have given theirs.
  template <class Fn>
  double reduce(int rank, double v, Fn&& combine) {
    values_[rank] = v;
    sync_.arrive_and_wait();
    double r = values_[0];
    for (int k = 1; k < parts_; ++k) r = combine(r, values_[k]);
    sync_.arrive_and_wait();  // nobody overwrites a value before all have read them
    return r;
  }

 private:
  struct Box {
    std::mutex m;
    std::condition_variable cv;
    std::deque<std::vector<std::byte>> queue;
  };
  int parts_;
  std::vector<Box> boxes_;
  std::vector<double> values_;
  std::barrier<> sync_;
};

class ThreadTransport : public dem::Transport {
 public:
  ThreadTransport(ThreadHub& hub, int rank) : hub_(hub), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return hub_.parts(); }
  void exchange(int to, const std::vector<std::byte>& out, int from, std::vector<std::byte>& in) override {
    if (to >= 0) hub_.send(rank_, to, out);
    in.clear();
    if (from >= 0) in = hub_.receive(from, rank_);
  }
  bool any(bool local) override {
    return hub_.reduce(rank_, local ? 1.0 : 0.0, [](double a, double b) { return std::max(a, b); }) > 0;
  }
  double max(double local) override {
    return hub_.reduce(rank_, local, [](double a, double b) { return std::max(a, b); });
  }
  std::int64_t sum(std::int64_t local) override {
    return static_cast<std::int64_t>(
        hub_.reduce(rank_, static_cast<double>(local), [](double a, double b) { return a + b; }));
  }

 private:
  ThreadHub& hub_;
  int rank_;
};

}  // namespace sift::test
