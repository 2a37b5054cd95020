// The run file's layout (run_file_schema.hpp, docs/run-file.md).
#include "run_file_schema.hpp"

#include <algorithm>
#include <filesystem>
#include <initializer_list>
#include <system_error>
#include <utility>

#include "sift/core/events.hpp"
#include "sift/core/run_data.hpp"

namespace sift::core::run_schema {
namespace {

struct Field {
  const char* name;
  std::size_t mem_offset;
  hid_t mem_type;
  hid_t file_type;
  const char* unit;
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

Handle attempt_kind_enum(hid_t base) {
  Handle e(H5Tenum_create(base));
  const std::array<std::pair<const char*, std::uint8_t>, 3> values = {
      {{"landing", 0}, {"crossing", 1}, {"unknown", 2}}};
  for (const auto& [name, v] : values) H5Tenum_insert(e.get(), name, &v);
  return e;
}

Handle outflow_kind_enum(hid_t base) {
  Handle e(H5Tenum_create(base));
  const std::uint8_t under = 0, over = 1;
  H5Tenum_insert(e.get(), "undersize", &under);
  H5Tenum_insert(e.get(), "oversize", &over);
  return e;
}

}  // namespace

static_assert(sizeof(AttemptOutcome) == 1 && sizeof(OutflowKind) == 1 && sizeof(AttemptKind) == 1,
              "enums are stored as uint8");

TableType attempt_type() {
  Handle mem_e = outcome_enum(H5T_NATIVE_UINT8), file_e = outcome_enum(H5T_STD_U8LE);
  Handle mem_k = attempt_kind_enum(H5T_NATIVE_UINT8), file_k = attempt_kind_enum(H5T_STD_U8LE);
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
       {"outcome", offsetof(E, outcome), mem_e.get(), file_e.get(), "1"},
       // Added 2026-12-25: a file written before has no member "kind", and HDF5's compound conversion
       // leaves the rows' default (kUnknown) in place, so older run files still read.
       {"kind", offsetof(E, kind), mem_k.get(), file_k.get(), "1"}});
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

std::vector<hsize_t> dims_of(hid_t dset) {
  Handle space(H5Dget_space(dset));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

Handle open_run_file(const std::string& path, unsigned flags) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError("run file", path + " (no such file)", kNotRunFile);
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError("run file", path + " (not an HDF5 file)", kNotRunFile);
  Handle f(H5Fopen(path.c_str(), flags, H5P_DEFAULT));
  if (!f) {
    const std::string why = h5::last_error_message();
    throw InputError("run file", path + " (cannot be opened" + (why.empty() ? "" : ": " + why) + ")",
                     kNotRunFile);
  }
  return f;
}

Handle open_object(hid_t file, const std::string& path, const char* name, bool group) {
  if (!h5::exists(file, name)) throw InputError(path + ":" + name, "missing", kNotRunFile);
  Handle h(group ? H5Gopen2(file, name, H5P_DEFAULT) : H5Dopen2(file, name, H5P_DEFAULT));
  if (!h)
    throw InputError(path + ":" + name, "cannot be opened (" + h5::last_error_message() + ")", kNotRunFile);
  return h;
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

}  // namespace sift::core::run_schema
