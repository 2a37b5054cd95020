// Harness (e): a run file (RUN.h5) whose stored values are damaged, read by core::read_run (behind
// `sift fit RUN.h5`, reports and studies). A valid small run is written once with core::RunFileWriter; each
// input is a list of edits applied to it through the HDF5 API, so that the file's structure (superblock,
// object headers, chunk index, checksums) stays valid and only VALUES change: bytes of rows of
// /events/attempts, /events/outflow, /events/feed and /summary, their row counts (H5Dset_extent), the
// numeric attributes of /parameters, the snapshot times and the checkpoint's time. HDF5 metadata is not
// fuzzed (a damaged object header or B-tree exercises libhdf5's own parser, not ours).
// Contract: read_run returns statistics that are finite and sane, or throws InputError.
//
// Input format, repeated until the bytes run out:  op (1 byte), then per op
//   op % 8 = 0..3  table (attempts, outflow, feed, summary): sel (1 byte), row (2 bytes), then
//                  sel < 128: length n (1 byte, n % 17 used), n bytes written over the row's stored bytes
//                  from offset sel; sel >= 128: a value index (1 byte): field sel - 128 (modulo the
//                  fields) of the row set to a special value (NaN, inf, -1, 0, huge, INT_MAX, ...)
//   op % 8 = 4     table (1 byte, % 4), rows (2 bytes): the table's new row count (shrunk or grown, new
//                  rows zero)
//   op % 8 = 5     attribute of /parameters (1 byte: seed, time_step_s, end_time_s, steady_from_s,
//                  segments), 8 bytes of its new value
//   op % 8 = 6     frame (1 byte), 8 bytes: a snapshot time (/particles/deck/*/time)
//   op % 8 = 7     8 bytes: /checkpoint's time_s attribute
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "case_invariants.hpp"
#include "fuzz_common.hpp"
#include "fuzz_files.hpp"
#include "sift/core/events.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"

namespace {

using namespace sift;
using fuzz::require;

constexpr const char* kTables[4] = {"/events/attempts", "/events/outflow", "/events/feed", "/summary"};
constexpr const char* kAttrs[5] = {"seed", "time_step_s", "end_time_s", "steady_from_s", "segments"};

// A small consistent run: 3 classes, 60 particles fed in [0, 1.5) s, each making a few attempts and
// leaving as undersize or oversize; steady window from 0.5 s.
void write_template(const std::string& path) {
  const std::string toml = std::string(fuzz::kBaseCase);
  core::Case c = core::parse_case(toml);
  std::vector<core::FeedEvent> fed;
  std::vector<core::AttemptEvent> att;
  std::vector<core::OutflowEvent> out;
  std::vector<core::ClassSummary> sum(c.feed.classes.size());
  for (std::size_t k = 0; k < sum.size(); ++k) sum[k].diameter = c.feed.classes[k].diameter;
  for (std::uint64_t i = 0; i < 60; ++i) {
    const auto cls = static_cast<std::int32_t>(i % sum.size());
    const double t0 = 0.025 * static_cast<double>(i), mass = 1e-5 * (1 + cls);
    fed.push_back({t0, i, cls, 0.01, mass});
    const int n = 1 + static_cast<int>(i % 4);
    const bool passes = i % 3 != 2;
    for (int a = 1; a <= n; ++a) {
      core::AttemptEvent e;
      e.time_s = t0 + 0.01 * a;
      e.particle = i;
      e.size_class = cls;
      e.x = 1e-3;
      e.y = 0.02 * a;
      e.z = -1e-4;
      e.normal_speed = 0.1;
      e.tangential_speed = 0.2;
      e.attempt_number = a;
      e.outcome = a == n && passes ? core::AttemptOutcome::kPass : core::AttemptOutcome::kFailure;
      att.push_back(e);
    }
    core::OutflowEvent o;
    o.time_s = t0 + 0.01 * n + 0.005;
    o.particle = i;
    o.size_class = cls;
    o.y = passes ? 0.02 * n : 0.2;
    o.mass_kg = mass;
    o.fed_time_s = t0;
    o.attempts = n;
    o.kind = passes ? core::OutflowKind::kUndersize : core::OutflowKind::kOversize;
    out.push_back(o);
    auto& s = sum[static_cast<std::size_t>(cls)];
    ++s.fed_count;
    s.fed_mass_kg += mass;
    (passes ? s.undersize_count : s.oversize_count) += 1;
    (passes ? s.undersize_mass_kg : s.oversize_mass_kg) += mass;
  }
  core::RunFileWriter w(path, c, 1, c.run.time_step_s);
  w.append(std::span<const core::FeedEvent>(fed));
  w.append(std::span<const core::AttemptEvent>(att));
  w.append(std::span<const core::OutflowEvent>(out));
  std::vector<core::Vec3> pos = {{1e-3, 0.05, 2e-3}, {3e-3, 0.07, 2e-3}}, vel = {{0, 0.1, 0}, {0, 0.1, 0}};
  std::vector<double> dia = {c.feed.classes[0].diameter, c.feed.classes[1].diameter};
  std::vector<std::int32_t> cls = {0, 1};
  std::vector<std::uint64_t> id = {100, 101};
  w.write_snapshot({10, 0.5, pos, vel, dia, cls, id});
  std::vector<std::byte> state(64, std::byte{7});
  w.checkpoint(state, 20, 1.0);
  w.write_snapshot({30, 1.5, pos, vel, dia, cls, id});
  w.write_summary(sum);
  w.finish();
}

struct Template {
  std::string dir, work;
  std::vector<char> bytes;
};

const Template& the_template() {
  static const Template t = [] {
    Template t;
    t.dir = fuzz::files_dir();
    const std::string path = t.dir + "/template.h5";
    write_template(path);
    std::ifstream in(path, std::ios::binary);
    t.bytes.assign(std::istreambuf_iterator<char>(in), {});
    t.work = t.dir + "/work.h5";
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return t;
  }();
  return t;
}

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  bool take(void* out, std::size_t k) {
    if (n < k) return false;
    std::memcpy(out, p, k);
    p += k;
    n -= k;
    return true;
  }
};

// One table's stored rows, edited in memory and written back once (each chunk read or written costs a
// deflate pass: the tables' chunks hold 8192 rows).
struct Table {
  hid_t dataset = -1, type = -1;  // the file's own type as the memory type: raw bytes, no conversion
  std::size_t row_size = 0, rows = 0, rows0 = 0;
  std::vector<unsigned char> bytes;
  bool dirty = false;
};

bool open_table(hid_t f, const char* name, Table& t) {
  if (t.dataset >= 0) return true;
  t.dataset = H5Dopen2(f, name, H5P_DEFAULT);
  if (t.dataset < 0) return false;
  t.type = H5Dget_type(t.dataset);
  t.row_size = H5Tget_size(t.type);
  const hid_t space = H5Dget_space(t.dataset);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  H5Sclose(space);
  t.rows = t.rows0 = static_cast<std::size_t>(n);
  t.bytes.assign(t.rows * t.row_size, 0);
  if (t.rows > 0) H5Dread(t.dataset, t.type, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.bytes.data());
  return true;
}

void close_table(Table& t) {
  if (t.dataset < 0) return;
  if (t.dirty) {
    const hsize_t n = t.rows;
    if (t.rows != t.rows0) H5Dset_extent(t.dataset, &n);
    if (t.rows > 0) H5Dwrite(t.dataset, t.type, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.bytes.data());
  }
  H5Tclose(t.type);
  H5Dclose(t.dataset);
}

// Values that break arithmetic, for typed edits of one field.
constexpr double kSpecialReals[] = {std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    -1.0,
                                    0.0,
                                    -0.0,
                                    1e300,
                                    -1e300,
                                    5e-324,
                                    1e-3,
                                    0.5,
                                    1.0,
                                    2.0,
                                    1e6};
constexpr std::int64_t kSpecialInts[] = {
    -1,      0, 1, 2, 3, 255, 256, 0x7fffffff, -0x7fffffff - 1, 0x7fffffffffffffff, -0x7fffffffffffffff - 1,
    1000000, 4, 60};

// Field `member` of row `row` set to special value `which` (in the field's own class and size).
void edit_field(Table& t, std::uint8_t member, std::uint16_t row, std::uint8_t which) {
  if (t.rows == 0 || H5Tget_class(t.type) != H5T_COMPOUND) return;
  const int members = H5Tget_nmembers(t.type);
  if (members <= 0) return;
  const unsigned m = member % static_cast<unsigned>(members);
  const hid_t mt = H5Tget_member_type(t.type, m);
  const std::size_t size = H5Tget_size(mt), at = H5Tget_member_offset(t.type, m);
  unsigned char* p = t.bytes.data() + (row % t.rows) * t.row_size + at;
  if (H5Tget_class(mt) == H5T_FLOAT && size == 8) {
    const double v = kSpecialReals[which % std::size(kSpecialReals)];
    std::memcpy(p, &v, 8);
  } else if (size == 1 || size == 2 || size == 4 || size == 8) {
    const std::int64_t v = kSpecialInts[which % std::size(kSpecialInts)];
    std::memcpy(p, &v, size);  // little-endian: the low bytes
  }
  H5Tclose(mt);
  t.dirty = true;
}

void write_attr(hid_t obj, const char* name, const unsigned char value[8]) {
  if (H5Aexists(obj, name) <= 0) return;
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(a);
  if (H5Tget_size(type) == 8) H5Awrite(a, type, value);
  H5Tclose(type);
  H5Aclose(a);
}

void write_frame_time(hid_t f, std::uint8_t frame, const unsigned char value[8]) {
  const hid_t d = H5Dopen2(f, "/particles/deck/count/time", H5P_DEFAULT);
  if (d < 0) return;
  const hid_t space = H5Dget_space(d);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  if (n > 0) {
    std::vector<double> t(n);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data());
    std::memcpy(&t[frame % n], value, 8);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data());
  }
  H5Sclose(space);
  H5Dclose(d);
}

void apply_edits(const std::string& path, const std::uint8_t* data, std::size_t size) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) fuzz::fail("the template run file does not open");
  Table tables[4];
  Reader in{data, size};
  std::uint8_t op;
  while (in.take(&op, 1)) {
    const int kind = op % 8;
    if (kind <= 3) {
      Table& t = tables[kind];
      std::uint8_t sel;
      std::uint16_t row;
      if (!in.take(&sel, 1) || !in.take(&row, 2) || !open_table(f, kTables[kind], t)) break;
      if (sel & 0x80) {  // typed: field (sel & 0x7f) of the row set to a special value
        std::uint8_t which;
        if (!in.take(&which, 1)) break;
        edit_field(t, sel & 0x7f, row, which);
        continue;
      }
      std::uint8_t len;  // raw: len bytes over the row's stored bytes from offset sel
      if (!in.take(&len, 1)) break;
      const std::size_t n = std::min(static_cast<std::size_t>(len % 17), in.n);
      if (t.rows > 0) {
        const std::size_t at = sel % t.row_size, k = std::min(n, t.row_size - at);
        std::memcpy(t.bytes.data() + (row % t.rows) * t.row_size + at, in.p, k);
        t.dirty = true;
      }
      in.p += n;
      in.n -= n;
    } else if (kind == 4) {
      std::uint8_t which;
      std::uint16_t rows;
      if (!in.take(&which, 1) || !in.take(&rows, 2)) break;
      Table& t = tables[which % 4];
      if (!open_table(f, kTables[which % 4], t)) break;
      t.rows = rows % 512;
      t.bytes.resize(t.rows * t.row_size, 0);
      t.dirty = true;
    } else if (kind == 5) {
      std::uint8_t which;
      unsigned char v[8];
      if (!in.take(&which, 1) || !in.take(v, 8)) break;
      const hid_t g = H5Gopen2(f, "/parameters", H5P_DEFAULT);
      write_attr(g, kAttrs[which % 5], v);
      H5Gclose(g);
    } else if (kind == 6) {
      std::uint8_t frame;
      unsigned char v[8];
      if (!in.take(&frame, 1) || !in.take(v, 8)) break;
      write_frame_time(f, frame, v);
    } else {
      unsigned char v[8];
      if (!in.take(v, 8)) break;
      const hid_t d = H5Dopen2(f, "/checkpoint", H5P_DEFAULT);
      if (d >= 0) {
        write_attr(d, "time_s", v);
        H5Dclose(d);
      }
    }
  }
  for (auto& t : tables) close_table(t);
  if (H5Fclose(f) < 0) fuzz::fail("the edited run file does not close");
}

void check(const core::RunData& r) {
  fuzz::check_case(r.config, "run config", /*steady_within_run=*/false);
  require(std::isfinite(r.end_time_s) && r.end_time_s >= 0, "end time not finite >= 0");
  require(std::isnan(r.mass_balance_error_kg)
              ? r.summary.empty()
              : r.mass_balance_error_kg >= 0 && std::isfinite(r.mass_balance_error_kg),
          "mass balance error not finite >= 0");
  for (const auto& s : r.summary)
    require(s.fed_count >= 0 && s.undersize_count >= 0 && s.oversize_count >= 0 && s.on_deck_count >= 0,
            "a negative count in the summary");
  const std::size_t nc = r.config.feed.classes.size();
  require(r.passing.classes.size() == nc && r.attempts.size() == nc, "classes other than the case's");
  for (std::size_t k = 0; k < nc; ++k) {
    const auto& c = r.passing.classes[k];
    const std::string cls = "class " + std::to_string(k);
    require(fuzz::finite_non_negative(c.fed_count) && fuzz::finite_non_negative(c.leaving_count) &&
                fuzz::finite_non_negative(c.passed_count) && c.passed_count <= c.leaving_count,
            cls + ": counts");
    require(fuzz::finite_non_negative(c.fed_mass_kg) && fuzz::finite_non_negative(c.passed_mass_kg) &&
                fuzz::finite_non_negative(c.leaving_mass_kg),
            cls + ": masses not finite >= 0");
    require(std::isfinite(c.fraction_passing) && c.fraction_passing >= 0 && c.fraction_passing <= 1,
            cls + ": fraction passing outside [0, 1]");
    require(std::isfinite(c.dispersion) && c.dispersion >= 1, cls + ": dispersion not finite >= 1");
    require(c.along_deck_fraction.size() == static_cast<std::size_t>(r.config.run.segments),
            cls + ": along-deck fractions not one per segment");
    double share = 0;
    for (double s : c.along_deck_fraction) {
      require(std::isfinite(s) && s >= 0 && s <= 1, cls + ": an along-deck fraction outside [0, 1]");
      share += s;
    }
    require(share <= c.fraction_passing + 1e-9,
            cls + ": along-deck fractions sum above the fraction passing");
    const auto& a = r.attempts[k];
    require(a.attempts >= 0 && a.passes >= 0 && a.passes <= a.attempts, cls + ": attempts and passes");
    const bool none = a.attempts == 0;
    require(none ? std::isnan(a.p_single_attempt) : (a.p_single_attempt >= 0 && a.p_single_attempt <= 1),
            cls + ": p per attempt outside [0, 1]");
    require(a.p_ci_low >= 0 && a.p_ci_low <= a.p_ci_high && a.p_ci_high <= 1, cls + ": p interval");
    require(std::isfinite(a.p_dispersion) && a.p_dispersion >= 1, cls + ": p dispersion");
    require(std::isnan(a.mean_attempts_to_pass) || a.mean_attempts_to_pass >= 1, cls + ": mean attempts");
    require(std::isnan(a.mean_residence_time_s) || fuzz::finite_non_negative(a.mean_residence_time_s),
            cls + ": mean residence time not finite >= 0");
    require(std::isnan(a.attempts_per_m) || (std::isfinite(a.attempts_per_m) && a.attempts_per_m >= 0),
            cls + ": attempts per m");
    for (double p : {a.constant_hazard_p_value, a.geometric_law_p_value})
      require(std::isnan(p) || (p >= 0 && p <= 1), cls + ": a p-value outside [0, 1]");
    for (const auto& h : a.hazard)
      require(h.at_risk >= 0 && h.passes >= 0 && h.passes <= h.at_risk && h.ci_low >= 0 && h.ci_high <= 1,
              cls + ": a life-table row");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Template& t = the_template();
  {
    std::ofstream out(t.work, std::ios::binary | std::ios::trunc);
    out.write(t.bytes.data(), static_cast<std::streamsize>(t.bytes.size()));
  }
  apply_edits(t.work, data, size);
  core::RunData r;
  if (!fuzz::accepted([&] { r = core::read_run(t.work); })) return 0;
  check(r);
  return 0;
}
