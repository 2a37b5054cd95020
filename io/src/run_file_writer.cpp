// The run-file writer (layout in run_file_schema.hpp and docs/run-file.md).
//
// Writer: rows are buffered and written in blocks into RUN.h5.partial; a checkpoint closes the partial,
// copies it to RUN.h5.tmp and renames that onto RUN.h5, so RUN.h5 is always a complete file as of a
// checkpoint. The checkpoint records how many rows every table and how many snapshot frames it covers:
// --resume cuts the tables back to those counts, so the rows the DEM regenerates after the checkpoint
// replace, rather than duplicate, whatever was written after it.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <tuple>

#include "hdf5_util.hpp"
#include "run_file_schema.hpp"
#include "run_file_xdmf.hpp"
#include "sift/core/errors.hpp"
#include "sift/io/run_file.hpp"

namespace sift::core {
namespace {

namespace fs = std::filesystem;
using namespace run_schema;

// The writer holds at most this many rows of a table before writing them out.
constexpr std::size_t kFlushRows = kTableChunkRows;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "snapshot writes treat Vec3 arrays as n x 3 doubles");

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
  bool stopped = false;  // the stop rule's mark is in the file (mark_stopped)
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
  if (h5::exists(f, kSummary)) {
    Handle d = open_object(f, path, kSummary);
    m->stopped = h5::has_attr(d.get(), "stopped_by_rule") &&
                 h5::read_attr_i64(d.get(), "stopped_by_rule", path, kSummary) != 0;
  }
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

void RunFileWriter::mark_stopped(double time_s) {
  impl_->require_open();
  h5::QuietErrors quiet;
  Handle d(
      h5::check(H5Dopen2(impl_->file.get(), kSummary, H5P_DEFAULT), impl_->partial, kSummary, "cannot open"));
  h5::write_attr_i64(d.get(), "stopped_by_rule", 1);
  h5::write_attr_f64(d.get(), "stop_time_s", time_s);
  impl_->stopped = true;
}

bool RunFileWriter::stopped_by_rule() const {
  return impl_->stopped;
}

std::vector<FeedEvent> RunFileWriter::feed_rows() {
  impl_->require_open();
  h5::QuietErrors quiet;
  impl_->flush();
  return read_table<FeedEvent>(impl_->file.get(), impl_->partial, kFeed, impl_->feed_t);
}

std::vector<OutflowEvent> RunFileWriter::outflow_rows() {
  impl_->require_open();
  h5::QuietErrors quiet;
  impl_->flush();
  return read_table<OutflowEvent>(impl_->file.get(), impl_->partial, kOutflow, impl_->outflow_t);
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

void remove_run_file(const std::string& path) {
  std::error_code ec;
  for (const std::string& p :
       {path, path + ".partial", path + ".tmp", xdmf_path_for(path), xdmf_path_for(path) + ".tmp"})
    fs::remove(p, ec);
}

}  // namespace sift::core
