// sift._sift: the compiled half of the Python package (docs/python.md). Each function here calls the
// library functions the matching `sift` command calls, so that Python and the command line give the same
// numbers; documents the command line prints as JSON cross as JSON text (the same nlohmann::json
// functions build them), and the pure-Python package (python/sift/) turns them into objects, numpy arrays
// and DataFrames.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "sift/calibration/bands.hpp"
#include "sift/calibration/data_set.hpp"
#include "sift/calibration/fit.hpp"
#include "sift/calibration/fit_file.hpp"
#include "sift/calibration/least_squares.hpp"
#include "sift/core/case_schema.hpp"
#include "sift/core/cpu.hpp"
#include "sift/core/errors.hpp"
#include "sift/core/units.hpp"
#include "sift/dem/screen_simulation.hpp"
#include "sift/io/case.hpp"
#include "sift/io/run_file.hpp"
#include "sift/process_models/conveying.hpp"
#include "sift/process_models/partition.hpp"
#include "sift/process_models/registry.hpp"
#include "sift/report/report.hpp"
#include "sift/workflows/explore.hpp"
#include "sift/workflows/optimize.hpp"
#include "sift/workflows/run_files.hpp"
#include "sift/workflows/run_json.hpp"
#include "sift/workflows/study.hpp"

namespace py = pybind11;
using namespace sift;

namespace {

// ---- errors: the library's two kinds become the package's sift.InputError and sift.RuntimeFailure,
// defined in Python (sift/_errors.py) so that they carry field, value and allowed as attributes.
void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const core::InputError& e) {
    py::object cls = py::module_::import("sift._errors").attr("InputError");
    py::object err = cls(e.what(), e.field(), e.value(), e.allowed());
    PyErr_SetObject(cls.ptr(), err.ptr());
  } catch (const core::RuntimeFailure& e) {
    py::object cls = py::module_::import("sift._errors").attr("RuntimeFailure");
    PyErr_SetObject(cls.ptr(), cls(e.what()).ptr());
  }
}

// ---- the case schema (core/case_schema.hpp): what sift.Case validates a key against on set.
py::list case_schema() {
  py::list out;
  for (const auto& k : core::case_schema()) {
    py::dict d;
    d["section"] = std::string(k.section);
    d["key"] = std::string(k.key);
    d["field"] = k.field();
    d["unit"] = std::string(k.unit);
    const char* kinds[] = {"number", "integer", "string", "number_array"};
    d["kind"] = kinds[static_cast<int>(k.kind)];
    d["lo"] = k.range.lo;
    d["hi"] = k.range.hi;
    d["lo_open"] = k.range.lo_open;
    d["hi_open"] = k.range.hi_open;
    d["hi_key"] = std::string(k.range.hi_key);
    d["range"] = k.kind == core::KeyKind::kString ? std::string("string") : core::format_range(k.range);
    d["required"] = k.required;
    d["default"] = k.default_value ? py::cast(*k.default_value) : py::none();
    d["default_note"] = std::string(k.default_note);
    d["note"] = std::string(k.note);
    d["meaning"] = std::string(k.meaning);
    d["sweepable"] = k.sweepable();
    out.append(d);
  }
  return out;
}

// The case's text through the loader (the whole validation `sift simulate` does), and what it derived.
py::dict derived(const core::Case& c) {
  py::dict d;
  d["time_step_s"] = c.run.time_step_s;
  d["end_time_s"] = c.run.end_time_s;
  d["steady_from_s"] = c.run.steady_from_s;
  d["checkpoint_every_s"] = c.run.checkpoint_every_s;
  d["segments"] = c.run.segments;
  d["seed"] = c.run.seed;
  d["name"] = c.design.name;
  d["source_text"] = c.source_text;
  return d;
}

py::dict check_case(const std::string& text, const std::string& origin) {
  return derived(core::parse_case(text, origin));
}

// A case file read as `sift simulate CASE` reads it (the same messages for a missing or bad file).
py::dict load_case(const std::string& path) {
  return derived(core::load_case(path));
}

// ---- run files: `sift attempts --json` and the raw event tables, one numpy array per column.
std::string read_run_json(const std::string& path, std::optional<double> steady_from) {
  core::RunData r;
  {
    py::gil_scoped_release nogil;
    r = core::read_run(path, steady_from);
  }
  nlohmann::json j = workflows::run_json(r);
  j["run_file"] = path;
  return j.dump();
}

template <class Row, class F>
py::array column(const std::vector<Row>& rows, F get) {
  using T = decltype(get(rows[0]));
  py::array_t<T> a(static_cast<py::ssize_t>(rows.size()));
  auto* p = a.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) p[i] = get(rows[i]);
  return a;
}

py::dict read_events(const std::string& path, const std::string& table) {
  py::dict d;
  if (table == "attempts") {
    const auto rows = core::read_attempt_events(path);
    d["time_s"] = column(rows, [](const core::AttemptEvent& e) { return e.time_s; });
    d["particle"] = column(rows, [](const core::AttemptEvent& e) { return e.particle; });
    d["size_class"] = column(rows, [](const core::AttemptEvent& e) { return e.size_class; });
    d["x"] = column(rows, [](const core::AttemptEvent& e) { return e.x; });
    d["y"] = column(rows, [](const core::AttemptEvent& e) { return e.y; });
    d["z"] = column(rows, [](const core::AttemptEvent& e) { return e.z; });
    d["normal_speed"] = column(rows, [](const core::AttemptEvent& e) { return e.normal_speed; });
    d["tangential_speed"] = column(rows, [](const core::AttemptEvent& e) { return e.tangential_speed; });
    d["attempt_number"] = column(rows, [](const core::AttemptEvent& e) { return e.attempt_number; });
    d["outcome"] =
        column(rows, [](const core::AttemptEvent& e) { return static_cast<std::uint8_t>(e.outcome); });
    d["kind"] = column(rows, [](const core::AttemptEvent& e) { return static_cast<std::uint8_t>(e.kind); });
  } else if (table == "outflow") {
    const auto rows = core::read_outflow_events(path);
    d["time_s"] = column(rows, [](const core::OutflowEvent& e) { return e.time_s; });
    d["particle"] = column(rows, [](const core::OutflowEvent& e) { return e.particle; });
    d["size_class"] = column(rows, [](const core::OutflowEvent& e) { return e.size_class; });
    d["y"] = column(rows, [](const core::OutflowEvent& e) { return e.y; });
    d["mass_kg"] = column(rows, [](const core::OutflowEvent& e) { return e.mass_kg; });
    d["fed_time_s"] = column(rows, [](const core::OutflowEvent& e) { return e.fed_time_s; });
    d["attempts"] = column(rows, [](const core::OutflowEvent& e) { return e.attempts; });
    d["kind"] = column(rows, [](const core::OutflowEvent& e) { return static_cast<std::uint8_t>(e.kind); });
  } else if (table == "feed") {
    const auto rows = core::read_feed_events(path);
    d["time_s"] = column(rows, [](const core::FeedEvent& e) { return e.time_s; });
    d["particle"] = column(rows, [](const core::FeedEvent& e) { return e.particle; });
    d["size_class"] = column(rows, [](const core::FeedEvent& e) { return e.size_class; });
    d["y"] = column(rows, [](const core::FeedEvent& e) { return e.y; });
    d["mass_kg"] = column(rows, [](const core::FeedEvent& e) { return e.mass_kg; });
  } else {
    throw core::InputError("table", table, "attempts, outflow or feed");
  }
  return d;
}

// ---- snapshots: the frame index at once, one frame's arrays when asked (core::SnapshotReader).
py::dict snapshot_index(const std::string& path) {
  const core::SnapshotReader r(path);
  py::dict d;
  d["time_s"] = py::array_t<double>(static_cast<py::ssize_t>(r.size()), r.times().data());
  d["step"] = py::array_t<std::int64_t>(static_cast<py::ssize_t>(r.size()), r.steps().data());
  d["count"] = py::array_t<std::int64_t>(static_cast<py::ssize_t>(r.size()), r.counts().data());
  return d;
}

py::dict snapshot_frame(const std::string& path, std::size_t index) {
  core::SnapshotFrame f;
  {
    py::gil_scoped_release nogil;
    f = core::SnapshotReader(path).frame(index);
  }
  const auto n = static_cast<py::ssize_t>(f.size());
  auto vectors = [n](const std::vector<core::Vec3>& v) {
    py::array_t<double> a({n, py::ssize_t{3}});
    auto* p = a.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      p[3 * i] = v[static_cast<std::size_t>(i)].x;
      p[3 * i + 1] = v[static_cast<std::size_t>(i)].y;
      p[3 * i + 2] = v[static_cast<std::size_t>(i)].z;
    }
    return a;
  };
  py::dict d;
  d["step"] = f.step;
  d["time_s"] = f.time_s;
  d["position"] = vectors(f.position);
  d["velocity"] = vectors(f.velocity);
  d["diameter"] = py::array_t<double>(n, f.diameter.data());
  d["size_class"] = py::array_t<std::int32_t>(n, f.size_class.data());
  d["id"] = py::array_t<std::uint64_t>(n, f.id.data());
  return d;
}

// ---- the conveying law (process_models/conveying.hpp): the bed's speed from the stroke and the incline.
py::dict conveying_motion(double amplitude_mm, double frequency_hz, double angle_deg, double incline_deg,
                          double friction, double distance_m) {
  auto in = [](const char* field, double v, double lo, double hi, const char* allowed) {
    if (!(v >= lo && v <= hi)) throw core::InputError(field, std::to_string(v), allowed);
  };
  in("amplitude_mm", amplitude_mm, 0, 1000, "[0, 1000] mm");
  in("frequency_hz", frequency_hz, 0, 1e4, "[0, 1e4] Hz");
  in("angle_deg", angle_deg, 0, 90, "[0, 90] degrees to the deck");
  in("incline_deg", incline_deg, -45, 45, "[-45, 45] degrees");
  in("friction", friction, 1e-6, 10, "(0, 10]");
  in("distance_m", distance_m, 1e-6, 1e3, "(0, 1000] m");
  core::ScreenDesign s;
  s.amplitude = core::units::from_mm(amplitude_mm);
  s.frequency_hz = frequency_hz;
  s.vibration_angle_rad = core::units::from_deg(angle_deg);
  s.incline_rad = core::units::from_deg(incline_deg);
  const std::vector<double> at = {distance_m};
  const auto path = process_models::convey(s, friction, at);
  const double t = path.arrival_time_s[0];
  py::dict d;
  d["speed_m_s"] = std::isfinite(t) && t > 0 ? distance_m / t : 0.0;
  d["impacts_per_s"] = path.impacts_per_s;
  d["flight_fraction"] = path.flight_fraction;
  d["landing_angle_deg"] = path.landing_angle_rad * 180.0 / std::numbers::pi;
  d["impact_speed_m_s"] = path.impact_speed_m_s;
  d["slip_per_m"] = path.cycle_speed_m_s > 0 ? path.slip_speed_m_s / path.cycle_speed_m_s : 0.0;
  d["normal_throw_number"] = process_models::normal_throw_number(s);
  return d;
}

// ---- models and fits: `sift fit --list-models`, `sift fit` (its --json document and its fit file).
py::list list_models() {
  py::list out;
  for (const auto& m : process_models::model_registry()) {
    py::list params;
    for (const auto& p : m.parameters) {
      py::dict pd;
      pd["name"] = p.name;
      pd["unit"] = p.unit;
      pd["lower"] = p.lower;
      pd["upper"] = p.upper;
      pd["default"] = p.default_value;
      pd["description"] = p.description;
      params.append(pd);
    }
    py::dict md;
    md["name"] = m.name;
    md["description"] = m.description;
    md["parameters"] = params;
    out.append(md);
  }
  return out;
}

py::tuple fit(const std::vector<std::string>& inputs, const std::string& model_name, bool overall,
              bool along_deck, bool p_attempt, bool attempts_per_m, bool leave_one_out,
              const std::string& global, const std::string& fit_path, bool attempt_kinds) {
  // The same checks and options as apps/sift/cmd_fit.cpp, in the same order, so that the same mistake
  // gives the same message.
  if (model_name.empty())
    throw core::InputError("--model", "(missing)", "a model name (see sift fit --list-models)");
  if (inputs.empty()) throw core::InputError("INPUT", "(none)", "one or more run files or CSV files");
  calibration::FitOptions fo;
  fo.terms.overall = overall;
  fo.terms.along_deck = along_deck;
  fo.terms.p_attempt = p_attempt;
  fo.terms.attempts_per_m = attempts_per_m;
  fo.terms.attempt_kinds = attempt_kinds;
  fo.leave_one_out = leave_one_out;
  if (global == "direct-l") {
    fo.solver.global = calibration::GlobalAlgorithm::kDirectL;
  } else if (global == "mlsl") {
    fo.solver.global = calibration::GlobalAlgorithm::kMlsl;
  } else {
    throw core::InputError("--global", global, "direct-l or mlsl");
  }
  nlohmann::json result, file;
  {
    py::gil_scoped_release nogil;
    const auto model = process_models::find_model(model_name);
    std::vector<calibration::DesignData> data;
    for (const auto& path : inputs) {
      auto part = workflows::load_data_file(path);
      data.insert(data.end(), part.begin(), part.end());
    }
    const auto f = calibration::fit_model(model, data, fo);
    result = calibration::fit_to_json(f);
    file = calibration::fit_file_json(f, data, fit_path);
  }
  return py::make_tuple(result.dump(), file.dump());
}

// ---- predictions: many designs at once, vectorised over numpy columns of design keys.
//
// The model, its parameters and covariance come from a fit file's text read as `sift predict FIT.json`
// reads it (calibration::parse_fit_json, parameter_vector, parameter_covariance).
struct Predictor {
  process_models::ModelEntry model;
  std::vector<double> theta;
  calibration::ParameterCovariance cov;
};

Predictor predictor(const std::string& fit_text, const std::string& origin) {
  Predictor p;
  const auto fitted = calibration::parse_fit_json(fit_text, origin);
  p.model = process_models::find_model(fitted.model);
  p.theta = calibration::parameter_vector(p.model, fitted, origin);
  p.cov = calibration::parameter_covariance(p.model, fitted, origin);
  return p;
}

py::dict predict(
    const std::string& fit_text, const std::string& origin, const std::string& case_text,
    const std::string& case_origin,
    const std::map<std::string, py::array_t<double, py::array::c_style | py::array::forcecast>>& columns,
    bool bands, bool attempts) {
  const Predictor pr = predictor(fit_text, origin);
  const core::Case c = core::parse_case(case_text, case_origin);
  // Each column is a sweepable key (`sift predict --vary`'s), named "section.key" or "key", in the key's
  // unit, checked against the key's range as --vary checks FROM and TO.
  struct Column {
    const core::CaseKey* key;
    const double* values;
  };
  std::vector<Column> cols;
  py::ssize_t n = -1;
  std::string names;
  for (const auto* k : core::sweepable_keys()) names += (names.empty() ? "" : ", ") + std::string(k->key);
  for (const auto& [name, array] : columns) {
    const core::CaseKey* found = nullptr;
    for (const auto* k : core::sweepable_keys())
      if (name == k->key || name == k->field()) found = k;
    if (!found) throw core::InputError("designs", name, "columns named by the keys --vary sweeps: " + names);
    if (array.ndim() != 1) throw core::InputError("designs[" + name + "]", "an array", "a 1-d array");
    if (n >= 0 && array.shape(0) != n)
      throw core::InputError("designs[" + name + "]", std::to_string(array.shape(0)) + " values",
                             std::to_string(n) + " values, as the other columns");
    n = array.shape(0);
    const double* v = array.data();
    for (py::ssize_t i = 0; i < n; ++i)
      if (!std::isfinite(v[i]) || !found->range.contains(v[i]))
        throw core::InputError(found->field(), core::format_number(v[i]), core::format_range(found->range));
    cols.push_back({found, v});
  }
  if (n < 0) n = 1;  // no column: the case's own design
  const std::size_t classes = c.feed.classes.size();
  const bool with_bands = bands && !pr.cov.working.empty();
  // What the model says a DEM run would count (`sift predict --json`'s per-class attempt keys).
  const bool with_kinds = attempts && pr.model.attempt_kinds;
  if (attempts && !with_kinds && !(pr.model.attempts_per_m && pr.model.probability))
    throw core::InputError("attempts", "True",
                           "False: model " + pr.model.name + " has no attempt rate a DEM run could count");
  auto make = [&](std::size_t width) {
    return py::array_t<double>(width ? std::vector<py::ssize_t>{n, static_cast<py::ssize_t>(width)}
                                     : std::vector<py::ssize_t>{n});
  };
  py::array_t<double> passing = make(classes), pass_lo = make(with_bands ? classes : 0),
                      pass_hi = make(with_bands ? classes : 0);
  py::array_t<double> d50 = make(0), d25 = make(0), d75 = make(0), ep = make(0), imp = make(0),
                      sharp = make(0);
  py::array_t<double> d50_lo = make(0), d50_hi = make(0), ep_lo = make(0), ep_hi = make(0), imp_lo = make(0),
                      imp_hi = make(0);
  // One n x classes array per attempt key, each read off process_models::model_attempts: a member of the
  // result, or of its kinds.
  using process_models::AttemptKindPrediction;
  using process_models::ModelAttempts;
  struct AttemptColumn {
    const char* key;
    std::vector<double> ModelAttempts::*overall;
    std::vector<double> AttemptKindPrediction::*kind;
    py::array_t<double> array;
    const std::vector<double>& of(const ModelAttempts& a) const {
      return overall ? a.*overall : (*a.kinds).*kind;
    }
  };
  std::vector<AttemptColumn> attempt_columns;
  if (attempts)
    for (auto [key, member] : {std::pair{"attempts_per_m", &ModelAttempts::attempts_per_m},
                               std::pair{"p_per_attempt", &ModelAttempts::p_per_attempt}})
      attempt_columns.push_back({key, member, nullptr, make(classes)});
  if (with_kinds)
    for (auto [key, member] : {std::pair{"landings_per_m", &AttemptKindPrediction::landings_per_m},
                               std::pair{"crossings_per_m", &AttemptKindPrediction::crossings_per_m},
                               std::pair{"p_landing", &AttemptKindPrediction::p_landing},
                               std::pair{"p_crossing", &AttemptKindPrediction::p_crossing}})
      attempt_columns.push_back({key, nullptr, member, make(classes)});
  std::vector<double*> attempt_data;
  for (auto& col : attempt_columns) attempt_data.push_back(col.array.mutable_data());
  const std::vector<double> diameters = c.feed.diameters();
  {
    double* P = passing.mutable_data();
    double* PL = with_bands ? pass_lo.mutable_data() : nullptr;
    double* PH = with_bands ? pass_hi.mutable_data() : nullptr;
    double *D50 = d50.mutable_data(), *D25 = d25.mutable_data(), *D75 = d75.mutable_data(),
           *EP = ep.mutable_data(), *IMP = imp.mutable_data(), *SH = sharp.mutable_data();
    double *D50L = d50_lo.mutable_data(), *D50H = d50_hi.mutable_data(), *EPL = ep_lo.mutable_data(),
           *EPH = ep_hi.mutable_data(), *IL = imp_lo.mutable_data(), *IH = imp_hi.mutable_data();
    py::gil_scoped_release nogil;
    core::ScreenDesign d = c.design;
    core::Feed feed = c.feed;  // a feed-rate column sets this one
    for (py::ssize_t i = 0; i < n; ++i) {
      for (const auto& col : cols) col.key->set(d, feed, col.values[i]);
      core::PassingResult r;
      calibration::PredictionBands b;
      if (with_bands) {
        b = calibration::predict_with_bands(pr.model, pr.theta, pr.cov, d, feed, c.run.segments);
        r = b.prediction;
      } else {
        r = pr.model.predict(d, feed, pr.theta, c.run.segments);
      }
      for (std::size_t k = 0; k < classes; ++k) {
        P[i * classes + k] = 100.0 * r.classes[k].fraction_passing;
        if (with_bands) {
          PL[i * classes + k] = 100.0 * b.classes[k].passing.low;
          PH[i * classes + k] = 100.0 * b.classes[k].passing.high;
        }
      }
      if (attempts) {
        const auto a = process_models::model_attempts(pr.model, d, feed, pr.theta, c.run.segments);
        for (std::size_t m = 0; m < attempt_columns.size(); ++m)
          std::copy_n(attempt_columns[m].of(a).begin(), classes,
                      attempt_data[m] + i * static_cast<py::ssize_t>(classes));
      }
      const auto s = process_models::summarize_partition(diameters, r.partition_to_oversize());
      D50[i] = core::units::to_mm(s.d50);
      D25[i] = core::units::to_mm(s.d25);
      D75[i] = core::units::to_mm(s.d75);
      EP[i] = core::units::to_mm(s.ep);
      IMP[i] = s.imperfection;
      SH[i] = s.sharpness;
      const double nan = std::nan("");
      D50L[i] = with_bands ? core::units::to_mm(b.d50.low) : nan;
      D50H[i] = with_bands ? core::units::to_mm(b.d50.high) : nan;
      EPL[i] = with_bands ? core::units::to_mm(b.ep.low) : nan;
      EPH[i] = with_bands ? core::units::to_mm(b.ep.high) : nan;
      IL[i] = with_bands ? b.imperfection.low : nan;
      IH[i] = with_bands ? b.imperfection.high : nan;
    }
  }
  py::dict out;
  out["model"] = pr.model.name;
  py::dict params;
  for (std::size_t k = 0; k < pr.theta.size(); ++k)
    params[py::str(pr.model.parameters[k].name)] = pr.theta[k];
  out["parameters"] = params;
  py::list dmm;
  for (double x : diameters) dmm.append(core::units::to_mm(x));
  out["diameter_mm"] = dmm;
  out["percent_passing"] = passing;
  out["intervals"] = with_bands;
  if (with_bands) {
    out["percent_passing_ci_low"] = pass_lo;
    out["percent_passing_ci_high"] = pass_hi;
    out["d50_mm_ci_low"] = d50_lo;
    out["d50_mm_ci_high"] = d50_hi;
    out["ep_mm_ci_low"] = ep_lo;
    out["ep_mm_ci_high"] = ep_hi;
    out["imperfection_ci_low"] = imp_lo;
    out["imperfection_ci_high"] = imp_hi;
  }
  out["attempts"] = attempts;
  for (const auto& col : attempt_columns) out[col.key] = col.array;
  out["d50_mm"] = d50;
  out["d25_mm"] = d25;
  out["d75_mm"] = d75;
  out["ep_mm"] = ep;
  out["imperfection"] = imp;
  out["sharpness"] = sharp;
  return out;
}

// ---- simulate: `sift simulate` in this process (its single-process path: the same lock, overrides and
// run file, workflows/run_files.hpp), the GIL released while the engine runs.
//
// Interruption. The progress callback runs on this thread every 0.01 s of simulated time; it takes the GIL,
// lets Python run its signal handlers (PyErr_CheckSignals: Ctrl-C raises KeyboardInterrupt there) and
// calls the user's callback. When either raises, the run goes on to its next checkpoint and stops right
// after it is published, so the run file holds everything up to that checkpoint and `resume=True`
// continues it. A second Ctrl-C stops at once: the run file is then the previous checkpoint (the writer
// publishes only whole checkpoints, so it is never half-written either way).
struct StopNow {};

py::dict simulate(const std::string& case_text, const std::string& case_path, const std::string& output,
                  int threads, std::optional<double> end_time, std::optional<std::uint64_t> seed, bool resume,
                  const py::object& progress) {
  if (threads < 0 || threads > 1024)
    throw core::InputError("--threads", std::to_string(threads), "[1, 1024], or 0 for one per idle core");
  // The case's text (a file's as read, or a sift.Case's as it writes itself) is what the run file echoes
  // and what a resume compares, as `sift simulate` does with its file's text.
  core::Case c = core::parse_case(case_text, case_path);
  workflows::override_run(c, end_time, seed);
  if (threads == 0) threads = core::default_threads();

  // Released when this call ends (the lock is the process's otherwise, and a Python session may resume
  // the same run file later in the same process).
  struct Lock {
    int fd;
    ~Lock() { close(fd); }
  } lock{workflows::lock_run_file(output, "-o")};
  auto opened = workflows::open_run_file(c, output, resume, case_path);
  std::unique_ptr<core::RunFileWriter> out = std::move(opened.writer);
  const std::vector<std::byte> state = std::move(opened.state);
  const bool resumed = !state.empty();
  const double resumed_at = opened.time_s;

  std::optional<py::error_already_set> raised;  // the first Python exception of a callback
  double stop_after_checkpoint = -1;            // >= 0: stop once a checkpoint later than this is out
  auto last_checkpoint = [&] {
    try {
      return core::last_checkpoint_time(output);
    } catch (const core::InputError&) {
      return 0.0;  // not published yet
    }
  };
  const auto wall0 = std::chrono::steady_clock::now();
  double sim_time = 0;
  std::int64_t particle_steps = 0;
  {
    py::gil_scoped_release nogil;
    dem::ScreenSimulation sim(c, threads, c.run.seed, nullptr);
    if (resumed) sim.load(state);
    auto on_progress = [&](const dem::Progress& p) {
      {
        py::gil_scoped_acquire gil;
        try {
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          // Once a stop is asked for, the callback is not called again: only a second Ctrl-C counts.
          if (!progress.is_none() && !raised)
            progress(py::dict(py::arg("time_s") = p.time_s, py::arg("end_time_s") = p.end_time_s,
                              py::arg("on_deck") = p.on_deck, py::arg("passed") = p.passed,
                              py::arg("oversize") = p.oversize, py::arg("fed") = p.fed));
        } catch (py::error_already_set& e) {
          if (raised) throw StopNow{};  // a second interruption
          raised.emplace(std::move(e));
        }
      }
      if (raised && stop_after_checkpoint < 0) stop_after_checkpoint = last_checkpoint();
      if (raised && last_checkpoint() > stop_after_checkpoint) throw StopNow{};
    };
    try {
      sim.run_to(c.run.end_time_s, out.get(), on_progress);
      out->finish();
    } catch (const StopNow&) {
      // stopped after a checkpoint (or at once on a second interruption): `raised` says why
    }
    sim_time = sim.time();
    particle_steps = sim.particle_steps();
    out.reset();  // the writer lets go of its partial file; the published one stays
  }
  if (raised) {
    raised->restore();
    throw py::error_already_set();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  py::dict d;
  d["run_file"] = output;
  d["time_s"] = sim_time;
  d["wall_s"] = wall;
  d["threads"] = threads;
  d["resumed_from_s"] = resumed ? py::cast(resumed_at) : py::none();
  d["particle_steps"] = particle_steps;
  return d;
}

// ---- the workflows (sift/workflows/*.hpp), run as the command line runs them, with the `sift` binary
// the package names as the parent of the DEM runs, the GIL released, and the progress lines to a Python
// callable (None: stderr, as the command prints them).
workflows::LogSink sink(const py::object& log) {
  if (log.is_none()) return {};
  return [log](const std::string& line) {
    py::gil_scoped_acquire gil;
    log(line);
  };
}

py::dict study(const std::string& study_path, const std::string& dir, int concurrent, bool no_run,
               double poll_s, const std::string& exe, const std::string& gnuplot, const py::object& log) {
  workflows::StudyOptions o;
  o.study_path = study_path;
  o.dir = dir;
  o.concurrent = concurrent;
  o.no_run = no_run;
  o.poll_s = poll_s;
  o.sift_executable = exe;
  if (!gnuplot.empty()) o.gnuplot = gnuplot;
  o.log = sink(log);
  workflows::StudyOutcome r;
  {
    py::gil_scoped_release nogil;
    r = workflows::run_study(o);
  }
  py::dict d;
  d["analysed"] = r.analysed;
  d["dir"] = r.dir;
  d["runs"] = r.runs;
  d["models"] = r.models;
  return d;
}

std::string explore(const std::string& space_path, const std::string& dir, int threads, double poll_s,
                    const std::string& exe, const py::object& log) {
  workflows::ExploreOptions o;
  o.space_path = space_path;
  o.dir = dir;
  o.threads = threads;
  o.poll_s = poll_s;
  o.sift_executable = exe;
  o.log = sink(log);
  nlohmann::json j;
  {
    py::gil_scoped_release nogil;
    j = workflows::run_explore(o);
  }
  return j.dump();
}

std::string optimize(const std::string& goal_path, const std::string& output, bool verify,
                     std::optional<double> verify_end_time, std::optional<int> threads,
                     const std::string& exe, const py::object& log) {
  workflows::OptimizeOptions o;
  o.goal_path = goal_path;
  o.output = output;
  o.verify = verify;
  o.verify_end_time = verify_end_time;
  o.threads = threads;
  o.sift_executable = exe;
  o.log = sink(log);
  nlohmann::json j;
  {
    py::gil_scoped_release nogil;
    j = workflows::optimize_json(workflows::run_optimize(o));
  }
  return j.dump();
}

py::dict write_report(const std::vector<std::string>& runs, const std::vector<std::string>& fits,
                      const std::string& output, bool pdf, const std::string& csv_dir,
                      const std::string& gnuplot) {
  report::ReportOptions o;
  o.runs = runs;
  o.fits = fits;
  o.output = output;
  o.pdf = pdf;
  o.csv_dir = csv_dir;
  if (!gnuplot.empty()) o.gnuplot = gnuplot;
  report::ReportFiles f;
  {
    py::gil_scoped_release nogil;
    f = report::write_report(o);
  }
  py::dict d;
  d["html"] = f.html;
  d["pdfs"] = f.pdfs;
  d["csvs"] = f.csvs;
  d["figures"] = f.figures;
  return d;
}

}  // namespace

PYBIND11_MODULE(_sift, m) {
  m.doc() = "sift's libraries for Python (the package sift wraps this module; docs/python.md)";
  py::register_exception_translator(&translate);
  m.def("case_schema", &case_schema);
  m.def("load_case", &load_case, py::arg("path"));
  m.def("check_case", &check_case, py::arg("text"), py::arg("origin"));
  m.def("read_run_json", &read_run_json, py::arg("path"), py::arg("steady_from") = py::none());
  m.def("last_checkpoint_time", &core::last_checkpoint_time, py::arg("path"));
  m.def("read_events", &read_events, py::arg("path"), py::arg("table"));
  m.def("snapshot_index", &snapshot_index, py::arg("path"));
  m.def("snapshot_frame", &snapshot_frame, py::arg("path"), py::arg("index"));
  m.def("conveying_motion", &conveying_motion, py::arg("amplitude_mm"), py::arg("frequency_hz"),
        py::arg("angle_deg"), py::arg("incline_deg"), py::arg("friction"), py::arg("distance_m"));
  m.def("list_models", &list_models);
  m.def("fit", &fit, py::arg("inputs"), py::arg("model"), py::arg("overall"), py::arg("along_deck"),
        py::arg("p_attempt"), py::arg("attempts_per_m"), py::arg("leave_one_out"), py::arg("global_"),
        py::arg("fit_path"), py::arg("attempt_kinds") = false);
  m.def("predict", &predict, py::arg("fit_text"), py::arg("origin"), py::arg("case_text"),
        py::arg("case_origin"), py::arg("columns"), py::arg("bands"), py::arg("attempts"));
  m.def("simulate", &simulate, py::arg("case_text"), py::arg("case_path"), py::arg("output"),
        py::arg("threads"), py::arg("end_time"), py::arg("seed"), py::arg("resume"), py::arg("progress"));
  m.def("study", &study, py::arg("study_path"), py::arg("dir"), py::arg("concurrent"), py::arg("no_run"),
        py::arg("poll_s"), py::arg("exe"), py::arg("gnuplot"), py::arg("log"));
  m.def("explore", &explore, py::arg("space_path"), py::arg("dir"), py::arg("threads"), py::arg("poll_s"),
        py::arg("exe"), py::arg("log"));
  m.def("optimize", &optimize, py::arg("goal_path"), py::arg("output"), py::arg("verify"),
        py::arg("verify_end_time"), py::arg("threads"), py::arg("exe"), py::arg("log"));
  m.def("report", &write_report, py::arg("runs"), py::arg("fits"), py::arg("output"), py::arg("pdf"),
        py::arg("csv_dir"), py::arg("gnuplot"));
}
