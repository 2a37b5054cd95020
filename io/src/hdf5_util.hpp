#pragma once
// Private helpers for io's HDF5 code (the run files): owning handles, a scoped silencer for HDF5's own error
// dumps, and typed attribute/dataset access that throws with the object's name instead of returning negative
// ids.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sift/core/errors.hpp"

namespace sift::core::h5 {

/// Owns one HDF5 identifier and closes it with the matching H5?close (chosen from the id's type).
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  /// Gives up ownership (for a close whose status must be checked).
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }
  explicit operator bool() const { return id_ >= 0; }
  void reset() {
    if (id_ < 0) return;
    switch (H5Iget_type(id_)) {
      case H5I_FILE:
        H5Fclose(id_);
        break;
      case H5I_GROUP:
        H5Gclose(id_);
        break;
      case H5I_DATASET:
        H5Dclose(id_);
        break;
      case H5I_DATASPACE:
        H5Sclose(id_);
        break;
      case H5I_DATATYPE:
        H5Tclose(id_);
        break;
      case H5I_ATTR:
        H5Aclose(id_);
        break;
      case H5I_GENPROP_LST:
        H5Pclose(id_);
        break;
      default:
        break;
    }
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

/// Turns HDF5's automatic error printing off for its lifetime and restores whatever was set before, so
/// the library's stack dumps never reach the user's terminal while the process-wide setting is left as found.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// The innermost message on HDF5's error stack (empty when none), to make failures explainable.
inline std::string last_error_message() {
  std::string msg;
  auto walk = [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
    // The stack is walked upward from the innermost call; the first description is the root cause.
    if (n == 0 && e->desc != nullptr) *static_cast<std::string*>(out) = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &msg);
  return msg;
}

/// Throws RuntimeFailure "<what> <object> in <file>: <hdf5 message>" when id < 0; returns the id otherwise.
inline hid_t check(hid_t id, const std::string& file, const std::string& object, const char* what) {
  if (id < 0) {
    const std::string why = last_error_message();
    throw RuntimeFailure(std::string(what) + " " + object + " in " + file + (why.empty() ? "" : ": " + why));
  }
  return id;
}
inline void check_status(herr_t status, const std::string& file, const std::string& object,
                         const char* what) {
  if (status < 0) check(H5I_INVALID_HID, file, object, what);
}

/// Whether a link `path` (absolute, nested groups allowed) exists in `loc`, without error if a parent is
/// missing (H5Lexists fails rather than answering "no" when an intermediate group is absent).
inline bool exists(hid_t loc, const std::string& path) {
  std::size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, pos);
    if (!prefix.empty() && prefix != "/" && H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

// Attributes ---------------------------------------------------------------------------------------------
namespace detail {
inline Handle string_type(bool variable, std::size_t size = 1) {
  Handle t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t.get(), variable ? H5T_VARIABLE : size);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}
inline void write_attr(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, hid_t space,
                       const void* data) {
  if (H5Aexists(obj, name) > 0) H5Adelete(obj, name);
  Handle a(H5Acreate2(obj, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (!a || H5Awrite(a.get(), mem_type, data) < 0)
    throw RuntimeFailure(std::string("cannot write attribute ") + name + ": " + last_error_message());
}
inline Handle open_attr(hid_t obj, const char* name, const std::string& file, const std::string& object) {
  if (H5Aexists(obj, name) <= 0)
    throw InputError(file + ":" + object, std::string("no attribute '") + name + "'",
                     "a run file written by sift simulate (docs/run-file.md)");
  return Handle(check(H5Aopen(obj, name, H5P_DEFAULT), file, object + "@" + name, "cannot open attribute"));
}
template <class T>
T read_attr_scalar(hid_t obj, const char* name, hid_t mem_type, const std::string& file,
                   const std::string& object) {
  Handle a = open_attr(obj, name, file, object);
  Handle space(H5Aget_space(a.get()));
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    throw InputError(file + ":" + object + "@" + name, "not a scalar", "one value");
  T v{};
  if (H5Aread(a.get(), mem_type, &v) < 0)
    throw InputError(file + ":" + object + "@" + name, "unreadable (" + last_error_message() + ")",
                     "a number");
  return v;
}
}  // namespace detail

inline void write_attr_string(hid_t obj, const char* name, const std::string& value) {
  // Variable-length: the text lives in the global heap, so long case files stay within attribute limits.
  Handle t = detail::string_type(true);
  Handle space(H5Screate(H5S_SCALAR));
  const char* p = value.c_str();
  detail::write_attr(obj, name, t.get(), t.get(), space.get(), &p);
}
inline void write_attr_strings(hid_t obj, const char* name, const std::vector<std::string>& values) {
  Handle t = detail::string_type(true);
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr));
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  detail::write_attr(obj, name, t.get(), t.get(), space.get(), p.data());
}
inline void write_attr_i64(hid_t obj, const char* name, std::int64_t value) {
  Handle space(H5Screate(H5S_SCALAR));
  detail::write_attr(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, space.get(), &value);
}
inline void write_attr_u64(hid_t obj, const char* name, std::uint64_t value) {
  Handle space(H5Screate(H5S_SCALAR));
  detail::write_attr(obj, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, space.get(), &value);
}
inline void write_attr_f64(hid_t obj, const char* name, double value) {
  Handle space(H5Screate(H5S_SCALAR));
  detail::write_attr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(), &value);
}
inline void write_attr_i32s(hid_t obj, const char* name, const std::vector<std::int32_t>& values) {
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr));
  detail::write_attr(obj, name, H5T_STD_I32LE, H5T_NATIVE_INT32, space.get(), values.data());
}
inline bool has_attr(hid_t obj, const char* name) {
  return H5Aexists(obj, name) > 0;
}

inline std::vector<std::string> read_attr_strings(hid_t obj, const char* name, const std::string& file,
                                                  const std::string& object) {
  Handle a = detail::open_attr(obj, name, file, object);
  Handle ftype(H5Aget_type(a.get()));
  Handle space(H5Aget_space(a.get()));
  if (H5Tget_class(ftype.get()) != H5T_STRING)
    throw InputError(file + ":" + object + "@" + name, "not a string", "text");
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Handle t = detail::string_type(true);
    std::vector<char*> p(n, nullptr);
    if (H5Aread(a.get(), t.get(), p.data()) < 0)
      throw InputError(file + ":" + object + "@" + name, "unreadable", "text");
    for (char* s : p) {
      out.emplace_back(s != nullptr ? s : "");
      H5free_memory(s);
    }
  } else {
    // Fixed-length strings (another writer's choice): read them as they are and cut at the first NUL.
    const std::size_t size = H5Tget_size(ftype.get());
    Handle t = detail::string_type(false, size);
    std::vector<char> buf(n * size);
    if (H5Aread(a.get(), t.get(), buf.data()) < 0)
      throw InputError(file + ":" + object + "@" + name, "unreadable", "text");
    for (std::size_t i = 0; i < n; ++i) {
      std::string s(buf.data() + i * size, size);
      out.push_back(s.substr(0, s.find('\0')));
    }
  }
  return out;
}
inline std::string read_attr_string(hid_t obj, const char* name, const std::string& file,
                                    const std::string& object) {
  auto v = read_attr_strings(obj, name, file, object);
  if (v.size() != 1) throw InputError(file + ":" + object + "@" + name, "not a scalar", "one string");
  return v.front();
}
inline std::int64_t read_attr_i64(hid_t obj, const char* name, const std::string& file,
                                  const std::string& object) {
  return detail::read_attr_scalar<std::int64_t>(obj, name, H5T_NATIVE_INT64, file, object);
}
inline std::uint64_t read_attr_u64(hid_t obj, const char* name, const std::string& file,
                                   const std::string& object) {
  return detail::read_attr_scalar<std::uint64_t>(obj, name, H5T_NATIVE_UINT64, file, object);
}
inline double read_attr_f64(hid_t obj, const char* name, const std::string& file, const std::string& object) {
  return detail::read_attr_scalar<double>(obj, name, H5T_NATIVE_DOUBLE, file, object);
}

}  // namespace sift::core::h5
