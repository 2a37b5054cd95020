#pragma once
// A small binary writer/reader for checkpoint blobs: trivially copyable values and vectors of them,
// appended in order and read back in the same order. Checkpoints stay inside one build of sift (the run
// file records the version), so a raw memory image of plain structs is the honest and exact format:
// restoring it gives bit-identical state.
#include <cstddef>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sift::dem {

class StateWriter {
 public:
  // Reserving up front also spares GCC 12 a false -Wstringop-overflow on inserting into an empty vector.
  StateWriter() { bytes_.reserve(4096); }

  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* b = reinterpret_cast<const std::byte*>(&v);
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
  }
  template <class T>
  void put_vector(std::span<const T> v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    const auto* b = reinterpret_cast<const std::byte*>(v.data());
    bytes_.insert(bytes_.end(), b, b + v.size() * sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put_vector(std::span<const T>(v));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    const auto* b = reinterpret_cast<const std::byte*>(s.data());
    bytes_.insert(bytes_.end(), b, b + s.size());
  }
  std::vector<std::byte>& bytes() { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

class StateReader {
 public:
  explicit StateReader(std::span<const std::byte> b) : b_(b) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    take(&v, sizeof(T));
    return v;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    if (n > b_.size()) throw std::runtime_error("checkpoint: corrupt vector length");
    std::vector<T> v(n);
    take(v.data(), n * sizeof(T));
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    if (n > b_.size()) throw std::runtime_error("checkpoint: corrupt string length");
    std::string s(n, '\0');
    take(s.data(), n);
    return s;
  }
  bool done() const { return pos_ == b_.size(); }

 private:
  void take(void* out, std::size_t n) {
    if (pos_ + n > b_.size()) throw std::runtime_error("checkpoint: truncated state");
    // An empty vector's data() may be null, and memcpy with a null pointer is undefined even for 0 bytes.
    if (n == 0) return;
    std::memcpy(out, b_.data() + pos_, n);
    pos_ += n;
  }
  std::span<const std::byte> b_;
  std::size_t pos_ = 0;
};

}  // namespace sift::dem
