#pragma once
// The layout of a run file (docs/run-file.md), private to io: the names of its groups and datasets, its
// chunking and compression, the HDF5 types of its tables and snapshot elements, and the dataset access the
// writer, its resume and the reader share. One place, so that what is written is what is read.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hdf5_util.hpp"
#include "sift/core/errors.hpp"

namespace sift::core::run_schema {

using h5::Handle;

inline constexpr const char* kAttempts = "/events/attempts";
inline constexpr const char* kOutflow = "/events/outflow";
inline constexpr const char* kFeed = "/events/feed";
inline constexpr const char* kSummary = "/summary";
inline constexpr const char* kCheckpoint = "/checkpoint";
inline constexpr const char* kParameters = "/parameters";
inline constexpr const char* kDeck = "/particles/deck";
inline constexpr const char* kNotRunFile = "a run file written by sift simulate (docs/run-file.md)";

// Rows per chunk of the event tables (~0.5 MiB of attempts before compression): large enough for deflate
// to pay off, small enough that an append rewrites little.
inline constexpr hsize_t kTableChunkRows = 8192;
// Particles per chunk of a snapshot frame: a frame of up to this many particles is one chunk.
inline constexpr hsize_t kFrameChunkParticles = 8192;
inline constexpr unsigned kDeflateLevel = 4;

// ---- compound row types ---------------------------------------------------------------------------------

struct TableType {
  Handle mem, file;
  std::vector<std::string> units;  // one per member, in member order (the compound's `unit` attribute)
};

// Events (core/events.hpp) and the summary rows (core/run_data.hpp), each with its member units.
TableType attempt_type();
TableType outflow_type();
TableType feed_type();
TableType summary_type();

// ---- snapshot elements --------------------------------------------------------------------------------

struct Element {
  const char* name;
  int components;  // 3 for vectors, 1 for scalars, 0 for the per-frame particle count (value is 1-D)
  hid_t mem_type;
  hid_t file_type;
  const char* unit;
};

const std::array<Element, 6>& elements();
std::string element_path(const Element& e, const char* leaf);

/// The snapshot frames a file holds: per frame its step, time and particle count, and the padded width.
struct FrameIndex {
  std::vector<std::int64_t> steps, counts;
  std::vector<double> times;
  hsize_t max_particles = 0;
};

// ---- dataset access shared by the writer and the reader -----------------------------------------------

std::vector<hsize_t> dims_of(hid_t dset);
/// Opens a run file, or throws an InputError saying why it is not one.
Handle open_run_file(const std::string& path, unsigned flags);
/// Opens a dataset (or a group), or throws an InputError naming it.
Handle open_object(hid_t file, const std::string& path, const char* name, bool group = false);

template <class T>
std::vector<T> read_table(hid_t file, const std::string& path, const char* name, const TableType& type) {
  Handle d = open_object(file, path, name);
  const auto dims = dims_of(d.get());
  if (dims.size() != 1)
    throw InputError(path + ":" + name, "rank " + std::to_string(dims.size()), "a 1-D table");
  std::vector<T> rows(dims[0]);
  if (!rows.empty() && H5Dread(d.get(), type.mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()) < 0)
    throw InputError(path + ":" + name, "unreadable (" + h5::last_error_message() + ")", kNotRunFile);
  return rows;
}

template <class T>
std::vector<T> read_vector(hid_t file, const std::string& path, const std::string& name, hid_t mem_type) {
  Handle d = open_object(file, path, name.c_str());
  const auto dims = dims_of(d.get());
  if (dims.size() != 1) throw InputError(path + ":" + name, "rank " + std::to_string(dims.size()), "1-D");
  std::vector<T> v(dims[0]);
  if (!v.empty() && H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw InputError(path + ":" + name, "unreadable (" + h5::last_error_message() + ")", kNotRunFile);
  return v;
}

FrameIndex read_frame_index(hid_t file, const std::string& path);

}  // namespace sift::core::run_schema
