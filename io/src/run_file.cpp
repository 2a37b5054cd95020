// run.h5 writer and reader (layout in run_file.hpp and docs/run-file.md).
//
// Writer: rows are buffered and written in blocks into RUN.h5.partial; a checkpoint closes the partial,
// copies it to RUN.h5.tmp and renames that onto RUN.h5, so RUN.h5 is always a complete file as of a
// checkpoint. The checkpoint records how many rows every table and how many snapshot frames it covers:
// --resume cuts the tables back to those counts, so the rows the DEM regenerates after the checkpoint
// replace, rather than duplicate, whatever was written after it.
#include "sift/io/run_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "hdf5_util.hpp"
#include "sift/core/contact_time.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/case.hpp"
#include "sift/stats/attempt_stats.hpp"

namespace sift::core {
namespace {

namespace fs = std::filesystem;
using h5::Handle;

constexpr const char* kAttempts = "/events/attempts";
constexpr const char* kOutflow = "/events/outflow";
constexpr const char* kFeed = "/events/feed";
constexpr const char* kSummary = "/summary";
constexpr const char* kCheckpoint = "/checkpoint";
constexpr const char* kParameters = "/parameters";
constexpr const char* kDeck = "/particles/deck";
constexpr const char* kNotRunFile = "a run file written by sift simulate (docs/run-file.md)";

// Rows per chunk of the event tables (~0.5 MiB of attempts before compression): large enough for deflate
// to pay off, small enough that an append rewrites little.
constexpr hsize_t kTableChunkRows = 8192;
// Particles per chunk of a snapshot frame: a frame of up to this many particles is one chunk.
constexpr hsize_t kFrameChunkParticles = 8192;
// The writer holds at most this many rows of a table before writing them out.
constexpr std::size_t kFlushRows = kTableChunkRows;
constexpr unsigned kDeflateLevel = 4;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "snapshot writes treat Vec3 arrays as n x 3 doubles");

// ---- compound row types ---------------------------------------------------------------------------------

struct Field {
  const char* name;
  std::size_t mem_offset;
  hid_t mem_type;
  hid_t file_type;
  const char* unit;
};

struct TableType {
  Handle mem, file;
  std::vector<std::string> units;  // one per member, in member order (the compound's `unit` attribute)
};

// File types are packed little-endian standard types, so the file never carries the struct's padding
// bytes (whose contents are indeterminate) and reads the same on any machine.
TableType make_table_type(std::size_t mem_size, std::initializer_list<Field> fields) {
  std::size_t file_size = 0;
  for (const auto& f : fields) file_size += H5Tget_size(f.file_type);
  TableType t{Handle(H5Tcreate(H5T_COMPOUND, mem_size)), Handle(H5Tcreate(H5T_COMPOUND, file_size)), {}};
  std::size_t offset = 0;
  for (const auto& f : fields) {
    H5Tinsert(t.mem.get(), f.name, f.mem_offset, f.mem_type);
    H5Tinsert(t.file.get(), f.name, offset, f.file_type);
    offset += H5Tget_size(f.file_type);
    t.units.emplace_back(f.unit);
  }
  return t;
}

Handle outcome_enum(hid_t base) {
  Handle e(H5Tenum_create(base));
  const std::array<std::pair<const char*, std::uint8_t>, 3> values = {
      {{"failure", 0}, {"pass", 1}, {"open", 2}}};
  for (const auto& [name, v] : values) {
    // H5Tenum_insert reads the value in the memory representation of `base`; a uint8 is the same in both.
    H5Tenum_insert(e.get(), name, &v);
  }
  return e;
}

Handle outflow_kind_enum(hid_t base) {
  Handle e(H5Tenum_create(base));
  const std::uint8_t under = 0, over = 1;
  H5Tenum_insert(e.get(), "undersize", &under);
  H5Tenum_insert(e.get(), "oversize", &over);
  return e;
}

static_assert(sizeof(AttemptOutcome) == 1 && sizeof(OutflowKind) == 1, "enums are stored as uint8");

TableType attempt_type() {
  Handle mem_e = outcome_enum(H5T_NATIVE_UINT8), file_e = outcome_enum(H5T_STD_U8LE);
  using E = AttemptEvent;
  return make_table_type(
      sizeof(E),
      {{"time_s", offsetof(E, time_s), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "s"},
       {"particle", offsetof(E, particle), H5T_NATIVE_UINT64, H5T_STD_U64LE, "1"},
       {"size_class", offsetof(E, size_class), H5T_NATIVE_INT32, H5T_STD_I32LE, "1"},
       {"x", offsetof(E, x), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m"},
       {"y", offsetof(E, y), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m"},
       {"z", offsetof(E, z), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m"},
       {"normal_speed", offsetof(E, normal_speed), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m/s"},
       {"tangential_speed", offsetof(E, tangential_speed), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m/s"},
       {"attempt_number", offsetof(E, attempt_number), H5T_NATIVE_INT32, H5T_STD_I32LE, "1"},
       {"outcome", offsetof(E, outcome), mem_e.get(), file_e.get(), "1"}});
}

TableType outflow_type() {
  Handle mem_e = outflow_kind_enum(H5T_NATIVE_UINT8), file_e = outflow_kind_enum(H5T_STD_U8LE);
  using E = OutflowEvent;
  return make_table_type(sizeof(E),
                         {{"time_s", offsetof(E, time_s), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "s"},
                          {"particle", offsetof(E, particle), H5T_NATIVE_UINT64, H5T_STD_U64LE, "1"},
                          {"size_class", offsetof(E, size_class), H5T_NATIVE_INT32, H5T_STD_I32LE, "1"},
                          {"y", offsetof(E, y), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m"},
                          {"mass_kg", offsetof(E, mass_kg), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "kg"},
                          {"fed_time_s", offsetof(E, fed_time_s), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "s"},
                          {"attempts", offsetof(E, attempts), H5T_NATIVE_INT32, H5T_STD_I32LE, "1"},
                          {"kind", offsetof(E, kind), mem_e.get(), file_e.get(), "1"}});
}

TableType feed_type() {
  using E = FeedEvent;
  return make_table_type(sizeof(E),
                         {{"time_s", offsetof(E, time_s), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "s"},
                          {"particle", offsetof(E, particle), H5T_NATIVE_UINT64, H5T_STD_U64LE, "1"},
                          {"size_class", offsetof(E, size_class), H5T_NATIVE_INT32, H5T_STD_I32LE, "1"},
                          {"y", offsetof(E, y), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m"},
                          {"mass_kg", offsetof(E, mass_kg), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "kg"}});
}

TableType summary_type() {
  using E = ClassSummary;
  const hid_t d = H5T_NATIVE_DOUBLE, fd = H5T_IEEE_F64LE, i = H5T_NATIVE_INT64, fi = H5T_STD_I64LE;
  return make_table_type(sizeof(E), {{"diameter", offsetof(E, diameter), d, fd, "m"},
                                     {"fed_count", offsetof(E, fed_count), i, fi, "1"},
                                     {"undersize_count", offsetof(E, undersize_count), i, fi, "1"},
                                     {"oversize_count", offsetof(E, oversize_count), i, fi, "1"},
                                     {"on_deck_count", offsetof(E, on_deck_count), i, fi, "1"},
                                     {"fed_mass_kg", offsetof(E, fed_mass_kg), d, fd, "kg"},
                                     {"undersize_mass_kg", offsetof(E, undersize_mass_kg), d, fd, "kg"},
                                     {"oversize_mass_kg", offsetof(E, oversize_mass_kg), d, fd, "kg"},
                                     {"on_deck_mass_kg", offsetof(E, on_deck_mass_kg), d, fd, "kg"}});
}

// ---- snapshot elements --------------------------------------------------------------------------------

struct Element {
  const char* name;
  int components;  // 3 for vectors, 1 for scalars, 0 for the per-frame particle count (value is 1-D)
  hid_t mem_type;
  hid_t file_type;
  const char* unit;
};

const std::array<Element, 6>& elements() {
  static const std::array<Element, 6> e = {{
      {"position", 3, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m"},
      {"velocity", 3, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m/s"},
      {"diameter", 1, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, "m"},
      {"size_class", 1, H5T_NATIVE_INT32, H5T_STD_I32LE, "1"},
      {"id", 1, H5T_NATIVE_UINT64, H5T_STD_U64LE, "1"},
      {"count", 0, H5T_NATIVE_INT64, H5T_STD_I64LE, "1"},
  }};
  return e;
}

std::string element_path(const Element& e, const char* leaf) {
  return std::string(kDeck) + "/" + e.name + "/" + leaf;
}

// ---- low-level dataset helpers ------------------------------------------------------------------------

Handle link_create_plist() {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}

// An extendible chunked dataset, compressed (shuffle + deflate) and tagged with its unit.
void create_extendible(hid_t file, const std::string& file_name, const std::string& name, hid_t type,
                       std::vector<hsize_t> dims, std::vector<hsize_t> chunk, const void* fill,
                       hid_t fill_mem_type) {
  std::vector<hsize_t> max(dims.size(), H5S_UNLIMITED);
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data()));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
  H5Pset_shuffle(dcpl.get());
  H5Pset_deflate(dcpl.get(), kDeflateLevel);
  // A checksum of every stored (compressed) chunk, checked by HDF5 on each read: a run file damaged after
  // writing (a flipped byte in a copy) fails to read, naming the dataset, instead of giving other numbers.
  H5Pset_fletcher32(dcpl.get());
  if (fill != nullptr) H5Pset_fill_value(dcpl.get(), fill_mem_type, fill);
  // Allocate chunks only when written, and fill them at allocation: unwritten padding of a frame then reads
  // as the fill value, deterministically.
  H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_ALLOC);
  Handle lcpl = link_create_plist();
  Handle d(h5::check(H5Dcreate2(file, name.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
                     file_name, name, "cannot create dataset"));
}

void set_unit(hid_t file, const std::string& name, const std::string& unit) {
  Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT));
  h5::write_attr_string(d.get(), "unit", unit);
}

std::vector<hsize_t> dims_of(hid_t dset) {
  Handle space(H5Dget_space(dset));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

// Writes `data` (shape `count`) at `start` of an already large enough dataset.
void write_block(hid_t dset, hid_t mem_type, const std::vector<hsize_t>& start,
                 const std::vector<hsize_t>& count, const void* data, const std::string& file_name,
                 const std::string& name) {
  for (hsize_t c : count)
    if (c == 0) return;
  Handle fspace(H5Dget_space(dset));
  H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
  h5::check_status(H5Dwrite(dset, mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, data), file_name, name,
                   "cannot write");
}

template <class T>
void append_rows(hid_t file, const std::string& file_name, const char* name, hid_t mem_type,
                 std::vector<T>& rows) {
  if (rows.empty()) return;
  Handle d(h5::check(H5Dopen2(file, name, H5P_DEFAULT), file_name, name, "cannot open"));
  const hsize_t n0 = dims_of(d.get()).at(0);
  const hsize_t n1 = n0 + rows.size();
  h5::check_status(H5Dset_extent(d.get(), &n1), file_name, name, "cannot extend");
  write_block(d.get(), mem_type, {n0}, {static_cast<hsize_t>(rows.size())}, rows.data(), file_name, name);
  rows.clear();
}

hsize_t row_count(hid_t file, const char* name) {
  Handle d(H5Dopen2(file, name, H5P_DEFAULT));
  if (!d) return 0;
  return dims_of(d.get()).at(0);
}

void truncate_rows(hid_t file, const std::string& file_name, const std::string& name, hsize_t rows,
                   std::optional<hsize_t> second_dim = std::nullopt) {
  Handle d(h5::check(H5Dopen2(file, name.c_str(), H5P_DEFAULT), file_name, name, "cannot open"));
  std::vector<hsize_t> dims = dims_of(d.get());
  if (dims.empty() || dims[0] < rows)
    throw InputError(file_name + ":" + name, std::to_string(dims.empty() ? 0 : dims[0]) + " rows",
                     "at least the " + std::to_string(rows) + " rows its checkpoint records");
  dims[0] = rows;
  if (second_dim && dims.size() > 1) dims[1] = *second_dim;
  h5::check_status(H5Dset_extent(d.get(), dims.data()), file_name, name, "cannot truncate");
}

std::string fmt_seconds(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// Copies a whole file and syncs it, with the system's own error for the first write that fails (ENOSPC on
// a full disk, EACCES, EROFS, ...). The destination is opened as a path, so whatever it names receives the
// bytes: the tests point it at /dev/full to see a full disk.
void copy_and_sync(const std::string& from, const std::string& to) {
  const auto fail = [&](const std::string& what, const std::string& file) {
    throw RuntimeFailure("cannot " + what + " " + file + ": " + std::strerror(errno));
  };
  const int in = ::open(from.c_str(), O_RDONLY);
  if (in < 0) fail("open", from);
  const int out = ::open(to.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (out < 0) {
    const int e = errno;
    ::close(in);
    errno = e;
    fail("create", to);
  }
  std::array<char, 1 << 16> buf;
  try {
    for (;;) {
      const ssize_t n = ::read(in, buf.data(), buf.size());
      if (n == 0) break;
      if (n < 0) {
        if (errno == EINTR) continue;
        fail("read", from);
      }
      for (ssize_t done = 0; done < n;) {
        const ssize_t w = ::write(out, buf.data() + done, static_cast<std::size_t>(n - done));
        if (w < 0) {
          if (errno == EINTR) continue;
          fail("write", to);
        }
        done += w;
      }
    }
    if (::fsync(out) != 0 && errno != EINVAL) fail("sync", to);  // EINVAL: a device that cannot sync
  } catch (...) {
    ::close(in);
    ::close(out);
    throw;
  }
  ::close(in);
  if (::close(out) != 0) fail("close", to);
}

std::string xdmf_path_for(const std::string& path) {
  return fs::path(path).replace_extension(".xdmf").string();
}

struct FrameIndex {
  std::vector<std::int64_t> steps, counts;
  std::vector<double> times;
  hsize_t max_particles = 0;
};

// One Polyvertex grid per non-empty frame, each taking a hyperslab (frame t, its first n particles) of the
// padded (frames x max_particles [x 3]) value datasets. Empty frames are left out: a zero-size hyperslab is
// not something every XDMF reader accepts.
void write_xdmf(const std::string& xdmf_path, const std::string& h5_name, const FrameIndex& f) {
  const std::string tmp = xdmf_path + ".tmp";
  {
    std::ofstream os(tmp, std::ios::trunc);
    if (!os) throw RuntimeFailure("cannot write " + tmp);
    os.precision(17);
    const hsize_t frames = f.counts.size();
    const hsize_t m = f.max_particles;
    os << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
       << "<Xdmf Version=\"2.0\">\n <Domain>\n"
       << "  <Grid Name=\"deck\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    auto slab = [&](std::ostream& o, hsize_t t, hsize_t n, const char* elem, int comps, const char* num_type,
                    int precision) {
      const bool vec = comps == 3;
      o << "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << n << (vec ? " 3" : "") << "\">\n"
        << "      <DataItem Dimensions=\"3 " << (vec ? 3 : 2) << "\" Format=\"XML\">" << t << " 0"
        << (vec ? " 0" : "") << "  1 1" << (vec ? " 1" : "") << "  1 " << n << (vec ? " 3" : "")
        << "</DataItem>\n"
        << "      <DataItem Dimensions=\"" << frames << " " << m << (vec ? " 3" : "") << "\" NumberType=\""
        << num_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << h5_name << ":" << kDeck
        << "/" << elem << "/value</DataItem>\n"
        << "     </DataItem>\n";
    };
    for (hsize_t t = 0; t < frames; ++t) {
      const auto n = static_cast<hsize_t>(f.counts[t]);
      if (n == 0) continue;
      os << "   <Grid Name=\"step " << f.steps[t] << "\" GridType=\"Uniform\">\n"
         << "    <Time Value=\"" << f.times[t] << "\"/>\n"
         << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
         << "\" NodesPerElement=\"1\"/>\n"
         << "    <Geometry GeometryType=\"XYZ\">\n";
      slab(os, t, n, "position", 3, "Float", 8);
      os << "    </Geometry>\n";
      os << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
      slab(os, t, n, "velocity", 3, "Float", 8);
      os << "    </Attribute>\n    <Attribute Name=\"diameter\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      slab(os, t, n, "diameter", 1, "Float", 8);
      os << "    </Attribute>\n    <Attribute Name=\"size_class\" AttributeType=\"Scalar\" "
            "Center=\"Node\">\n";
      slab(os, t, n, "size_class", 1, "Int", 4);
      os << "    </Attribute>\n    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      slab(os, t, n, "id", 1, "UInt", 8);
      os << "    </Attribute>\n   </Grid>\n";
    }
    os << "  </Grid>\n </Domain>\n</Xdmf>\n";
    if (!os) throw RuntimeFailure("cannot write " + tmp);
  }
  fs::rename(tmp, xdmf_path);
}

Handle open_run_file(const std::string& path, unsigned flags) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError("run file", path + " (no such file)", kNotRunFile);
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError("run file", path + " (not an HDF5 file)", kNotRunFile);
  Handle f(H5Fopen(path.c_str(), flags, H5P_DEFAULT));
  if (!f) {
    const std::string why = h5::last_error_message();
    throw InputError("run file", path + " (cannot be opened" + (why.empty() ? "" : ": " + why) + ")",
                     kNotRunFile);
  }
  return f;
}

Handle open_object(hid_t file, const std::string& path, const char* name, bool group = false) {
  if (!h5::exists(file, name)) throw InputError(path + ":" + name, "missing", kNotRunFile);
  Handle h(group ? H5Gopen2(file, name, H5P_DEFAULT) : H5Dopen2(file, name, H5P_DEFAULT));
  if (!h)
    throw InputError(path + ":" + name, "cannot be opened (" + h5::last_error_message() + ")", kNotRunFile);
  return h;
}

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

FrameIndex read_frame_index(hid_t file, const std::string& path) {
  FrameIndex f;
  const Element& count = elements().back();
  f.counts = read_vector<std::int64_t>(file, path, element_path(count, "value"), H5T_NATIVE_INT64);
  f.steps = read_vector<std::int64_t>(file, path, element_path(count, "step"), H5T_NATIVE_INT64);
  f.times = read_vector<double>(file, path, element_path(count, "time"), H5T_NATIVE_DOUBLE);
  if (f.steps.size() != f.counts.size() || f.times.size() != f.counts.size())
    throw InputError(path + ":" + element_path(count, "value"), std::to_string(f.counts.size()) + " frames",
                     "as many as its step and time datasets");
  Handle d = open_object(file, path, element_path(elements().front(), "value").c_str());
  f.max_particles = dims_of(d.get()).at(1);
  return f;
}

// ---- checks of what a run file holds (docs/testing.md, "Fuzzing") ---------------------------------------
//
// A run file's values are input like any other: a damaged or hand-edited file must fail with the path, the
// table and row or attribute, the value and the allowed range, never turn into an out-of-bounds index, a
// huge allocation, an integer overflow or a statistic that is silently wrong. The bounds are far outside
// anything sift simulate writes, and small enough that the statistics' sums stay finite and exact.

// Seconds: a case runs at most 1e6 s (case.cpp, run.end_time_s).
constexpr double kMaxTimeS = 1e9;
// Along-deck positions, m: a deck is at most 100 m long.
constexpr double kMaxAbsPositionM = 1e6;
// One particle's mass, kg (a 1 m sphere of 1e5 kg/m3 is 5.2e4 kg), and a class's summed masses.
constexpr double kMaxParticleMassKg = 1e6;
constexpr double kMaxClassMassKg = 1e22;
// A summary count: exact in a double, and the sum of four cannot overflow int64.
constexpr std::int64_t kMaxCount = std::int64_t{1} << 53;

std::string fmt_value(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string row_field(const std::string& path, const char* table, std::size_t row, const char* column) {
  return path + ":" + table + "[" + std::to_string(row) + "]." + column;
}

void check_real(double v, double lo, double hi, const std::string& path, const char* table, std::size_t row,
                const char* column) {
  if (!(v >= lo && v <= hi))
    throw InputError(row_field(path, table, row, column), fmt_value(v),
                     "a finite number in [" + fmt_value(lo) + ", " + fmt_value(hi) + "]");
}

void check_int(std::int64_t v, std::int64_t lo, std::int64_t hi, const std::string& path, const char* table,
               std::size_t row, const char* column) {
  if (v < lo || v > hi)
    throw InputError(row_field(path, table, row, column), std::to_string(v),
                     "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void check_rows(const std::string& path, std::span<const AttemptEvent> attempts,
                std::span<const OutflowEvent> outflow, std::span<const FeedEvent> feed,
                std::span<const ClassSummary> summary) {
  for (std::size_t i = 0; i < attempts.size(); ++i) {
    const auto& a = attempts[i];
    check_real(a.time_s, 0, kMaxTimeS, path, kAttempts, i, "time_s");
    for (auto [v, name] : {std::pair{a.x, "x"}, {a.y, "y"}, {a.z, "z"}})
      check_real(v, -kMaxAbsPositionM, kMaxAbsPositionM, path, kAttempts, i, name);
    check_real(a.normal_speed, -1e6, 1e6, path, kAttempts, i, "normal_speed");
    check_real(a.tangential_speed, 0, 1e6, path, kAttempts, i, "tangential_speed");
    check_int(a.attempt_number, 1, kMaxAttemptsPerParticle, path, kAttempts, i, "attempt_number");
    // An enum value outside the type reads as all bits set (HDF5's conversion): no outcome.
    check_int(static_cast<int>(a.outcome), 0, 2, path, kAttempts, i, "outcome");
  }
  for (std::size_t i = 0; i < outflow.size(); ++i) {
    const auto& o = outflow[i];
    check_real(o.time_s, 0, kMaxTimeS, path, kOutflow, i, "time_s");
    check_real(o.y, -kMaxAbsPositionM, kMaxAbsPositionM, path, kOutflow, i, "y");
    check_real(o.mass_kg, 0, kMaxParticleMassKg, path, kOutflow, i, "mass_kg");
    // Fed before it left: a residence time >= 0.
    check_real(o.fed_time_s, 0, o.time_s, path, kOutflow, i, "fed_time_s");
    check_int(o.attempts, 0, kMaxAttemptsPerParticle, path, kOutflow, i, "attempts");
    check_int(static_cast<int>(o.kind), 0, 1, path, kOutflow, i, "kind");
  }
  for (std::size_t i = 0; i < feed.size(); ++i) {
    const auto& f = feed[i];
    check_real(f.time_s, 0, kMaxTimeS, path, kFeed, i, "time_s");
    check_real(f.y, -kMaxAbsPositionM, kMaxAbsPositionM, path, kFeed, i, "y");
    check_real(f.mass_kg, 0, kMaxParticleMassKg, path, kFeed, i, "mass_kg");
  }
  for (std::size_t i = 0; i < summary.size(); ++i) {
    const auto& c = summary[i];
    check_real(c.diameter, std::numeric_limits<double>::min(), 1.0, path, kSummary, i, "diameter");
    for (auto [v, name] : {std::pair{c.fed_count, "fed_count"},
                           {c.undersize_count, "undersize_count"},
                           {c.oversize_count, "oversize_count"},
                           {c.on_deck_count, "on_deck_count"}})
      check_int(v, 0, kMaxCount, path, kSummary, i, name);
    for (auto [v, name] : {std::pair{c.fed_mass_kg, "fed_mass_kg"},
                           {c.undersize_mass_kg, "undersize_mass_kg"},
                           {c.oversize_mass_kg, "oversize_mass_kg"},
                           {c.on_deck_mass_kg, "on_deck_mass_kg"}})
      check_real(v, 0, kMaxClassMassKg, path, kSummary, i, name);
  }
}

// An attribute of /parameters or /checkpoint in [lo, hi]; `why` says where the range comes from.
double checked_attr(double v, double lo, double hi, const std::string& path, const char* object,
                    const char* name, const std::string& why = "") {
  if (!(v >= lo && v <= hi))
    throw InputError(path + ":" + object + "@" + name, fmt_value(v),
                     "a finite number in [" + fmt_value(lo) + ", " + fmt_value(hi) + "]" + why);
  return v;
}

}  // namespace

// ---- writer ------------------------------------------------------------------------------------------

struct RunFileWriter::Impl {
  std::string path, partial, tmp;
  std::string case_toml;
  Handle file;
  TableType attempt_t = attempt_type(), outflow_t = outflow_type(), feed_t = feed_type(),
            summary_t = summary_type();
  std::vector<AttemptEvent> pending_attempts;
  std::vector<OutflowEvent> pending_outflow;
  std::vector<FeedEvent> pending_feed;
  FrameIndex frames;
  std::vector<std::byte> checkpoint_state;
  std::int64_t checkpoint_step = 0;
  double checkpoint_time = 0;
  bool finished = false;

  void require_open() const {
    if (finished) throw std::logic_error("RunFileWriter used after finish(): " + path);
  }

  void open_partial() {
    file =
        Handle(h5::check(H5Fopen(partial.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), partial, "/", "cannot reopen"));
  }

  void flush() {
    append_rows(file.get(), partial, kAttempts, attempt_t.mem.get(), pending_attempts);
    append_rows(file.get(), partial, kOutflow, outflow_t.mem.get(), pending_outflow);
    append_rows(file.get(), partial, kFeed, feed_t.mem.get(), pending_feed);
  }

  // Everything is written and no object is left open, so closing really closes the file and its bytes are
  // complete on disk for the copy.
  void close_partial() {
    flush();
    const herr_t rc = H5Fclose(file.release());
    h5::check_status(rc, partial, "/", "cannot close");
  }

  void create_layout(const Case& c, std::uint64_t seed, double time_step_s) {
    const hid_t f = file.get();
    {
      Handle g(h5::check(H5Gcreate2(f, "/h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), partial, "/h5md",
                         "cannot create"));
      h5::write_attr_i32s(g.get(), "version", {1, 1});
      h5::write_attr_string(g.get(), "creator", "sift");
      h5::write_attr_string(g.get(), "creator_version", SIFT_VERSION);
      Handle cr(H5Gcreate2(g.get(), "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      h5::write_attr_string(cr.get(), "name", "sift");
      h5::write_attr_string(cr.get(), "version", SIFT_VERSION);
    }
    {
      Handle g(h5::check(H5Gcreate2(f, kParameters, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), partial,
                         kParameters, "cannot create"));
      h5::write_attr_string(g.get(), "case_toml", case_toml);
      h5::write_attr_string(g.get(), "sift_version", SIFT_VERSION);
      h5::write_attr_u64(g.get(), "seed", seed);
      h5::write_attr_f64(g.get(), "time_step_s", time_step_s);
      // The run control as resolved (command-line overrides included), which the TOML text may not show.
      h5::write_attr_f64(g.get(), "end_time_s", c.run.end_time_s);
      h5::write_attr_f64(g.get(), "steady_from_s", c.run.steady_from_s);
      h5::write_attr_i64(g.get(), "segments", c.run.segments);
    }
    {
      Handle lcpl = link_create_plist();
      Handle box(h5::check(
          H5Gcreate2(f, (std::string(kDeck) + "/box").c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), partial,
          kDeck, "cannot create"));
      h5::write_attr_i64(box.get(), "dimension", 3);
      h5::write_attr_strings(box.get(), "boundary", {"periodic", "none", "none"});
    }
    for (const Element& e : elements()) {
      const std::int32_t fill_class = -1;  // padding beyond a frame's particles is no class
      const bool is_class = std::string(e.name) == "size_class";
      std::vector<hsize_t> dims{0}, chunk{1};
      if (e.components > 0) {
        dims.push_back(0);
        chunk.push_back(kFrameChunkParticles);
      }
      if (e.components == 3) {
        dims.push_back(3);
        chunk.push_back(3);
      }
      const std::string value = element_path(e, "value"), step = element_path(e, "step"),
                        time = element_path(e, "time");
      create_extendible(f, partial, value, e.file_type, dims, chunk, is_class ? &fill_class : nullptr,
                        H5T_NATIVE_INT32);
      // Step and time are tiny per frame; 256 frames per chunk keeps them from fragmenting the file.
      create_extendible(f, partial, step, H5T_STD_I64LE, {0}, {256}, nullptr, 0);
      create_extendible(f, partial, time, H5T_IEEE_F64LE, {0}, {256}, nullptr, 0);
      set_unit(f, value, e.unit);
      set_unit(f, step, "1");
      set_unit(f, time, "s");
    }
    // The summary has one row per class: a small chunk.
    for (auto [name, type, chunk] :
         {std::tuple{kAttempts, &attempt_t, kTableChunkRows},
          std::tuple{kOutflow, &outflow_t, kTableChunkRows}, std::tuple{kFeed, &feed_t, kTableChunkRows},
          std::tuple{kSummary, &summary_t, hsize_t{64}}}) {
      create_extendible(f, partial, name, type->file.get(), {0}, {chunk}, nullptr, 0);
      Handle d(H5Dopen2(f, name, H5P_DEFAULT));
      // A table's columns have different units: `unit` lists them in column order.
      h5::write_attr_strings(d.get(), "unit", type->units);
    }
  }

  void write_frame(const Snapshot& s) {
    const hsize_t n = s.position.size();
    if (s.velocity.size() != n || s.diameter.size() != n || s.size_class.size() != n || s.id.size() != n)
      throw std::invalid_argument("Snapshot arrays differ in length (position has " + std::to_string(n) +
                                  ")");
    const hsize_t t = frames.counts.size();
    frames.max_particles = std::max(frames.max_particles, n);
    const std::int64_t count = static_cast<std::int64_t>(n);
    for (const Element& e : elements()) {
      const std::string vname = element_path(e, "value");
      Handle d(h5::check(H5Dopen2(file.get(), vname.c_str(), H5P_DEFAULT), partial, vname, "cannot open"));
      std::vector<hsize_t> dims = dims_of(d.get());
      dims[0] = t + 1;
      if (e.components > 0) dims[1] = frames.max_particles;
      h5::check_status(H5Dset_extent(d.get(), dims.data()), partial, vname, "cannot extend");
      const void* data = nullptr;
      const std::string name = e.name;
      if (name == "position")
        data = s.position.data();
      else if (name == "velocity")
        data = s.velocity.data();
      else if (name == "diameter")
        data = s.diameter.data();
      else if (name == "size_class")
        data = s.size_class.data();
      else if (name == "id")
        data = s.id.data();
      else
        data = &count;
      if (e.components == 0) {
        write_block(d.get(), e.mem_type, {t}, {1}, data, partial, vname);
      } else if (e.components == 1) {
        write_block(d.get(), e.mem_type, {t, 0}, {1, n}, data, partial, vname);
      } else {
        write_block(d.get(), e.mem_type, {t, 0, 0}, {1, n, 3}, data, partial, vname);
      }
      for (auto [leaf, mem, src] :
           {std::tuple{"step", H5T_NATIVE_INT64, static_cast<const void*>(&s.step)},
            std::tuple{"time", H5T_NATIVE_DOUBLE, static_cast<const void*>(&s.time_s)}}) {
        const std::string lname = element_path(e, leaf);
        Handle l(h5::check(H5Dopen2(file.get(), lname.c_str(), H5P_DEFAULT), partial, lname, "cannot open"));
        const hsize_t len = t + 1;
        h5::check_status(H5Dset_extent(l.get(), &len), partial, lname, "cannot extend");
        write_block(l.get(), mem, {t}, {1}, src, partial, lname);
      }
    }
    frames.counts.push_back(count);
    frames.steps.push_back(s.step);
    frames.times.push_back(s.time_s);
  }

  void store_checkpoint(std::span<const std::byte> state, std::int64_t step, double time_s) {
    flush();
    const hid_t f = file.get();
    if (!h5::exists(f, kCheckpoint)) {
      // One chunk holds a typical state; larger states span several (chunk size is fixed at creation).
      const hsize_t chunk = std::clamp<hsize_t>(state.size(), 4096, hsize_t{1} << 22);
      create_extendible(f, partial, kCheckpoint, H5T_STD_U8LE, {0}, {chunk}, nullptr, 0);
      set_unit(f, kCheckpoint, "1");
    }
    Handle d(h5::check(H5Dopen2(f, kCheckpoint, H5P_DEFAULT), partial, kCheckpoint, "cannot open"));
    const hsize_t size = state.size();
    h5::check_status(H5Dset_extent(d.get(), &size), partial, kCheckpoint, "cannot resize");
    write_block(d.get(), H5T_NATIVE_UINT8, {0}, {size}, state.data(), partial, kCheckpoint);
    h5::write_attr_i64(d.get(), "step", step);
    h5::write_attr_f64(d.get(), "time_s", time_s);
    // What the checkpoint covers: --resume truncates back to exactly this.
    h5::write_attr_i64(d.get(), "rows_attempts", static_cast<std::int64_t>(row_count(f, kAttempts)));
    h5::write_attr_i64(d.get(), "rows_outflow", static_cast<std::int64_t>(row_count(f, kOutflow)));
    h5::write_attr_i64(d.get(), "rows_feed", static_cast<std::int64_t>(row_count(f, kFeed)));
    h5::write_attr_i64(d.get(), "snapshot_frames", static_cast<std::int64_t>(frames.counts.size()));
    h5::write_attr_i64(d.get(), "snapshot_max_particles", static_cast<std::int64_t>(frames.max_particles));
    checkpoint_state.assign(state.begin(), state.end());
    checkpoint_step = step;
    checkpoint_time = time_s;
  }

  // Publish: the published file is replaced in one rename, so a reader sees the old or the new file whole.
  void publish(bool final) {
    close_partial();
    if (final) {
      fs::rename(partial, path);
    } else {
      try {
        copy_and_sync(partial, tmp);
      } catch (...) {
        std::error_code ignored;
        if (fs::is_regular_file(fs::symlink_status(tmp, ignored)))
          fs::remove(tmp, ignored);  // give the space back
        throw;
      }
      fs::rename(tmp, path);
    }
    write_xdmf(xdmf_path_for(path), fs::path(path).filename().string(), frames);
    if (!final) open_partial();
  }
};

RunFileWriter::RunFileWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RunFileWriter::RunFileWriter(const std::string& path, const Case& c, std::uint64_t seed, double time_step_s)
    : impl_(std::make_unique<Impl>()) {
  h5::QuietErrors quiet;
  auto& m = *impl_;
  m.path = path;
  m.partial = path + ".partial";
  m.tmp = path + ".tmp";
  if (c.source_text.empty())
    throw std::invalid_argument("RunFileWriter: Case::source_text is empty; the run file must echo the case");
  m.case_toml = c.source_text;
  m.file = Handle(H5Fcreate(m.partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  if (!m.file) throw InputError("output", path, "a path in a writable directory");
  m.create_layout(c, seed, time_step_s);
}

std::unique_ptr<RunFileWriter> RunFileWriter::resume(const std::string& path) {
  h5::QuietErrors quiet;
  auto m = std::make_unique<Impl>();
  m->path = path;
  m->partial = path + ".partial";
  m->tmp = path + ".tmp";
  open_run_file(path, H5F_ACC_RDONLY);  // a clear InputError before anything is copied
  fs::copy_file(path, m->partial, fs::copy_options::overwrite_existing);
  m->file = open_run_file(m->partial, H5F_ACC_RDWR);
  const hid_t f = m->file.get();
  {
    Handle g = open_object(f, path, kParameters, true);
    m->case_toml = h5::read_attr_string(g.get(), "case_toml", path, kParameters);
  }
  std::int64_t rows_attempts = 0, rows_outflow = 0, rows_feed = 0, frames = 0, max_particles = 0;
  if (h5::exists(f, kCheckpoint)) {
    Handle d = open_object(f, path, kCheckpoint);
    m->checkpoint_step = h5::read_attr_i64(d.get(), "step", path, kCheckpoint);
    m->checkpoint_time = h5::read_attr_f64(d.get(), "time_s", path, kCheckpoint);
    rows_attempts = h5::read_attr_i64(d.get(), "rows_attempts", path, kCheckpoint);
    rows_outflow = h5::read_attr_i64(d.get(), "rows_outflow", path, kCheckpoint);
    rows_feed = h5::read_attr_i64(d.get(), "rows_feed", path, kCheckpoint);
    frames = h5::read_attr_i64(d.get(), "snapshot_frames", path, kCheckpoint);
    max_particles = h5::read_attr_i64(d.get(), "snapshot_max_particles", path, kCheckpoint);
    m->checkpoint_state.resize(dims_of(d.get()).at(0));
    if (!m->checkpoint_state.empty() &&
        H5Dread(d.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, m->checkpoint_state.data()) < 0)
      throw InputError(path + ":" + kCheckpoint, "unreadable", kNotRunFile);
  }
  // Without a checkpoint the run restarts from nothing: every table is cut to zero rows.
  truncate_rows(f, path, kAttempts, static_cast<hsize_t>(rows_attempts));
  truncate_rows(f, path, kOutflow, static_cast<hsize_t>(rows_outflow));
  truncate_rows(f, path, kFeed, static_cast<hsize_t>(rows_feed));
  for (const Element& e : elements()) {
    truncate_rows(f, path, element_path(e, "value"), static_cast<hsize_t>(frames),
                  static_cast<hsize_t>(max_particles));
    truncate_rows(f, path, element_path(e, "step"), static_cast<hsize_t>(frames));
    truncate_rows(f, path, element_path(e, "time"), static_cast<hsize_t>(frames));
  }
  m->frames = read_frame_index(f, path);
  return std::unique_ptr<RunFileWriter>(new RunFileWriter(std::move(m)));
}

RunFileWriter::~RunFileWriter() {
  // Not finished: leave the partial consistent for inspection; RUN.h5 stays as of the last checkpoint.
  if (!impl_ || impl_->finished) return;
  try {
    h5::QuietErrors quiet;
    impl_->close_partial();
  } catch (...) {
    // A destructor cannot report; the published file is untouched either way.
  }
}

namespace {
/// Buffers rows for one event table and writes them out once enough have gathered (one code path for
/// the three tables).
template <class Row>
void buffer_rows(hid_t file, const std::string& partial, const char* table, hid_t mem_type,
                 std::vector<Row>& pending, std::span<const Row> rows) {
  pending.insert(pending.end(), rows.begin(), rows.end());
  if (pending.size() >= kFlushRows) {
    h5::QuietErrors quiet;
    append_rows(file, partial, table, mem_type, pending);
  }
}
}  // namespace

void RunFileWriter::append(std::span<const AttemptEvent> events) {
  impl_->require_open();
  buffer_rows(impl_->file.get(), impl_->partial, kAttempts, impl_->attempt_t.mem.get(),
              impl_->pending_attempts, events);
}

void RunFileWriter::append(std::span<const OutflowEvent> events) {
  impl_->require_open();
  buffer_rows(impl_->file.get(), impl_->partial, kOutflow, impl_->outflow_t.mem.get(), impl_->pending_outflow,
              events);
}

void RunFileWriter::append(std::span<const FeedEvent> events) {
  impl_->require_open();
  buffer_rows(impl_->file.get(), impl_->partial, kFeed, impl_->feed_t.mem.get(), impl_->pending_feed, events);
}

void RunFileWriter::write_snapshot(const Snapshot& s) {
  impl_->require_open();
  h5::QuietErrors quiet;
  impl_->write_frame(s);
}

void RunFileWriter::write_summary(std::span<const ClassSummary> classes) {
  impl_->require_open();
  h5::QuietErrors quiet;
  Handle d(
      h5::check(H5Dopen2(impl_->file.get(), kSummary, H5P_DEFAULT), impl_->partial, kSummary, "cannot open"));
  const hsize_t n = classes.size();
  h5::check_status(H5Dset_extent(d.get(), &n), impl_->partial, kSummary, "cannot resize");
  write_block(d.get(), impl_->summary_t.mem.get(), {0}, {n}, classes.data(), impl_->partial, kSummary);
}

void RunFileWriter::checkpoint(std::span<const std::byte> state, std::int64_t step, double time_s) {
  impl_->require_open();
  h5::QuietErrors quiet;
  // The previous checkpoint, moved aside (not copied), is what the published file still holds if this fails.
  std::vector<std::byte> previous_state = std::move(impl_->checkpoint_state);
  const std::int64_t previous_step = impl_->checkpoint_step;
  const double previous = impl_->checkpoint_time;
  const bool had_one = !previous_state.empty();
  try {
    impl_->store_checkpoint(state, step, time_s);
    impl_->publish(false);
  } catch (const std::exception& e) {
    // Nothing replaced the published file: it is whole, as of the previous checkpoint (if any).
    impl_->checkpoint_state = std::move(previous_state);
    impl_->checkpoint_step = previous_step;
    impl_->checkpoint_time = previous;
    throw RuntimeFailure(
        "the checkpoint at t = " + fmt_seconds(time_s) + " s could not be written (" + e.what() + "); " +
        impl_->path +
        (had_one ? " stays as it was at the previous checkpoint (t = " + fmt_seconds(previous) +
                       " s): make room or fix the folder, then resume with `sift simulate --resume`"
                 : " was not written yet: make room or fix the folder and start the run again"));
  }
}

std::vector<std::byte> RunFileWriter::last_checkpoint(std::int64_t* step, double* time_s) const {
  if (step != nullptr) *step = impl_->checkpoint_step;
  if (time_s != nullptr) *time_s = impl_->checkpoint_time;
  return impl_->checkpoint_state;
}

void RunFileWriter::finish() {
  impl_->require_open();
  h5::QuietErrors quiet;
  impl_->publish(true);
  impl_->finished = true;
}

const std::string& RunFileWriter::case_toml() const {
  return impl_->case_toml;
}

// ---- reader ------------------------------------------------------------------------------------------

std::vector<AttemptEvent> read_attempt_events(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  return read_table<AttemptEvent>(f.get(), path, kAttempts, attempt_type());
}

std::vector<OutflowEvent> read_outflow_events(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  return read_table<OutflowEvent>(f.get(), path, kOutflow, outflow_type());
}

std::vector<FeedEvent> read_feed_events(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  return read_table<FeedEvent>(f.get(), path, kFeed, feed_type());
}

RunData read_run(const std::string& path, std::optional<double> steady_from_s) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  const hid_t fid = f.get();
  RunData r;
  {
    Handle g = open_object(fid, path, kParameters, true);
    const std::string toml = h5::read_attr_string(g.get(), "case_toml", path, kParameters);
    r.config = parse_case(toml, path + ":/parameters@case_toml");
    r.seed = h5::read_attr_u64(g.get(), "seed", path, kParameters);
    r.config.run.seed = r.seed;
    // Resolved run control, where the writer stored it, wins over the TOML text (command-line overrides);
    // each is held to the range the case file's own key has (case.cpp).
    if (h5::has_attr(g.get(), "end_time_s"))
      r.config.run.end_time_s = checked_attr(h5::read_attr_f64(g.get(), "end_time_s", path, kParameters),
                                             std::numeric_limits<double>::min(), 1e6, path, kParameters,
                                             "end_time_s", " (as run.end_time_s)");
    if (h5::has_attr(g.get(), "steady_from_s")) {
      // Not held below end_time_s: a short window of a case (`sift simulate --end-time` before the case's
      // steady_from_s) is a valid run, analysed with --steady-from.
      const double v = h5::read_attr_f64(g.get(), "steady_from_s", path, kParameters);
      if (!(v >= 0 && v <= 1e6))
        throw InputError(path + ":" + kParameters + "@steady_from_s", fmt_value(v),
                         "a number in [0, 1e6] s (as run.steady_from_s)");
      r.config.run.steady_from_s = v;
    }
    if (h5::has_attr(g.get(), "segments")) {
      const std::int64_t v = h5::read_attr_i64(g.get(), "segments", path, kParameters);
      if (v < 1 || v > 10000)
        throw InputError(path + ":" + kParameters + "@segments", std::to_string(v),
                         "an integer in [1, 10000] (as run.segments)");
      r.config.run.segments = static_cast<int>(v);
    }
    const auto limits = time_step_limits(r.config.material, smallest_diameter(r.config.feed),
                                         r.config.run.max_impact_speed_m_s);
    r.time_step_s = checked_attr(h5::read_attr_f64(g.get(), "time_step_s", path, kParameters),
                                 std::numeric_limits<double>::min(), limits.stability * (1 + 1e-12), path,
                                 kParameters, "time_step_s", " (at most the case's stability limit)");
    r.config.run.time_step_s = r.time_step_s;
  }
  if (steady_from_s) {
    if (!(*steady_from_s >= 0 && std::isfinite(*steady_from_s)))
      throw InputError("steady_from_s", std::to_string(*steady_from_s), ">= 0 s");
    r.config.run.steady_from_s = *steady_from_s;
  }
  const auto attempts = read_table<AttemptEvent>(fid, path, kAttempts, attempt_type());
  const auto outflow = read_table<OutflowEvent>(fid, path, kOutflow, outflow_type());
  const auto feed = read_table<FeedEvent>(fid, path, kFeed, feed_type());
  if (h5::exists(fid, kSummary)) r.summary = read_table<ClassSummary>(fid, path, kSummary, summary_type());
  check_rows(path, attempts, outflow, feed, r.summary);
  // No summary (a file published at a checkpoint before the DEM wrote one): the balance is unknown.
  r.mass_balance_error_kg =
      r.summary.empty() ? std::numeric_limits<double>::quiet_NaN() : mass_balance_error_kg(r.summary);

  // The run's last time: whatever it recorded last (events, snapshots, checkpoint).
  double end = 0;
  for (const auto& e : attempts) end = std::max(end, e.time_s);
  for (const auto& e : outflow) end = std::max(end, e.time_s);
  for (const auto& e : feed) end = std::max(end, e.time_s);
  if (h5::exists(fid, element_path(elements().back(), "time"))) {
    const auto times =
        read_vector<double>(fid, path, element_path(elements().back(), "time"), H5T_NATIVE_DOUBLE);
    const std::string where = path + ":" + element_path(elements().back(), "time");
    for (std::size_t i = 0; i < times.size(); ++i) {
      if (!(times[i] >= 0 && times[i] <= kMaxTimeS))
        throw InputError(where + "[" + std::to_string(i) + "]", fmt_value(times[i]),
                         "a finite number in [0, " + fmt_value(kMaxTimeS) + "]");
      end = std::max(end, times[i]);
    }
  }
  if (h5::exists(fid, kCheckpoint)) {
    Handle d = open_object(fid, path, kCheckpoint);
    end = std::max(end, checked_attr(h5::read_attr_f64(d.get(), "time_s", path, kCheckpoint), 0, kMaxTimeS,
                                     path, kCheckpoint, "time_s"));
  }
  r.end_time_s = end;

  const std::vector<double> diameters = r.config.feed.diameters();
  const double steady = r.config.run.steady_from_s;
  r.passing = compute_passing(r.config.design, diameters, outflow, feed, steady, r.config.run.segments);
  r.attempts = compute_attempt_stats(diameters, attempts, outflow, feed, steady);
  return r;
}

double last_checkpoint_time(const std::string& path) {
  h5::QuietErrors quiet;
  Handle f = open_run_file(path, H5F_ACC_RDONLY);
  if (!h5::exists(f.get(), kCheckpoint)) return 0.0;
  Handle d = open_object(f.get(), path, kCheckpoint);
  return h5::read_attr_f64(d.get(), "time_s", path, kCheckpoint);
}

std::string design_label(const RunData& run, const std::string& source) {
  return run.config.design.name.empty() ? std::filesystem::path(source).stem().string()
                                        : run.config.design.name;
}

}  // namespace sift::core
