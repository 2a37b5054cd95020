"""sift from Python: cases, runs, fits, predictions, simulations and the workflows of the `sift` command
line, on the same libraries (docs/python.md).

    import sift
    case = sift.load_case("data/cases/base.toml")
    case.deck.aperture_y_mm = 7
    case.write("ay7.toml")
    sift.simulate(case, "ay7.h5", threads=2)
    run = sift.read_run("ay7.h5")
    fit = sift.fit(["ay7.h5", "base.h5"], model="reid-kinetic")
    fit.predict({"aperture_y_mm": [5, 6, 7]}, case=case)

The compiled half (sift._sift) calls the library functions the matching command calls; this package turns
what they return into objects, numpy arrays and (when pandas is installed) DataFrames.
"""

import json
import math
import os
import shutil
import subprocess
import tomllib

import numpy as np

from . import _sift
from . import _toml
from ._errors import InputError, RuntimeFailure

__all__ = [
    "Case", "Fit", "InputError", "Prediction", "Run", "RuntimeFailure", "Snapshots", "case_schema", "executable",
    "conveying_motion", "conveying_speed", "explore", "fit", "last_checkpoint_time", "list_models", "load_case", "load_fit", "optimize", "passage", "read_run", "report",
    "simulate", "study",
]


# ---- the sift executable: the parent of the DEM runs of study, explore and optimize (children, as the
# command line runs them: sift/workflows/child.hpp), and what passage runs.
def executable():
    """The `sift` binary the package runs: $SIFT_EXECUTABLE, else the one it was built (or installed) with,
    else `sift` on PATH."""
    env = os.environ.get("SIFT_EXECUTABLE")
    if env:
        return env
    try:
        from ._paths import SIFT_EXECUTABLE
    except ImportError:
        SIFT_EXECUTABLE = ""
    if SIFT_EXECUTABLE and os.access(SIFT_EXECUTABLE, os.X_OK):
        return SIFT_EXECUTABLE
    found = shutil.which("sift")
    if found:
        return found
    raise RuntimeFailure("no sift executable: set SIFT_EXECUTABLE to the path of the sift binary")


def _pandas():
    try:
        import pandas
    except ImportError:
        return None
    return pandas


# ---- cases ---------------------------------------------------------------------------------------------
_SCHEMA = _sift.case_schema()
_KEYS = {(k["section"], k["key"]): k for k in _SCHEMA}
_SECTIONS = list(dict.fromkeys(k["section"] for k in _SCHEMA))


def case_schema():
    """Every case key (core/case_schema.hpp): section, key, field, unit, kind, range, default, meaning."""
    return [dict(k) for k in _SCHEMA]


def _num(v):
    # As the loader's messages quote a number: 10 significant digits (core::detail::fmt_num).
    return "inf" if v == math.inf else "%.10g" % v


def _in_range(k, v, hi_value):
    hi = hi_value if k["hi_key"] else k["hi"]
    lo_ok = v > k["lo"] if k["lo_open"] else v >= k["lo"]
    hi_ok = v < hi if k["hi_open"] else v <= hi
    return lo_ok and hi_ok


def _range_text(k, hi_value):
    if not k["hi_key"]:
        return k["range"]
    return ("(" if k["lo_open"] else "[") + _num(k["lo"]) + ", " + _num(hi_value) + (")" if k["hi_open"] else "]")


class _Section:
    """One [section] of a case: its keys as attributes, checked against the schema when set."""

    def __init__(self, case, name):
        object.__setattr__(self, "_case", case)
        object.__setattr__(self, "_name", name)

    def _key(self, key):
        k = _KEYS.get((self._name, key))
        if k is None:
            names = ", ".join(kk for (s, kk) in _KEYS if s == self._name)
            raise InputError(f"{self._name}.{key} = (unknown key): allowed one of {names}",
                             f"{self._name}.{key}", "(unknown key)", "one of " + names)
        return k

    def __getattr__(self, key):
        if key.startswith("_"):
            raise AttributeError(key)
        k = self._key(key)
        table = self._case._data.get(self._name, {})
        if key in table:
            return table[key]
        return k["default"]  # None for a key the loader derives (run.time_step_s: automatic)

    def __setattr__(self, key, value):
        k = self._key(key)
        value = self._case._check(k, value)
        self._case._data.setdefault(self._name, {})[key] = value
        self._case._source = None  # no longer the file's text

    def __delattr__(self, key):
        k = self._key(key)
        if k["required"]:
            raise InputError(f"{k['field']} = (missing): allowed a value (the key is required)", k["field"],
                             "(missing)", "a value (the key is required)")
        self._case._data.get(self._name, {}).pop(key, None)
        self._case._source = None

    def __dir__(self):
        return [kk for (s, kk) in _KEYS if s == self._name]

    def __repr__(self):
        return f"[{self._name}] " + repr(self._case._data.get(self._name, {}))

    def to_dict(self):
        return dict(self._case._data.get(self._name, {}))


class Case:
    """A case file (docs/user-guide.md, "Case files"): sections and keys as the case schema has them.

    case.deck.aperture_y_mm = 7 checks the value against the key's range at once (InputError, as the
    loader would say it); case.write(path) checks the whole case with the loader itself (the rules that
    tie keys together: pitches, mass fractions, the time step) before it writes."""

    def __init__(self, data, path=None, source=None):
        object.__setattr__(self, "_data", data)
        object.__setattr__(self, "path", path)
        object.__setattr__(self, "_source", source)  # the file's text while unchanged

    def __getattr__(self, name):
        if name in _SECTIONS:
            return _Section(self, name)
        raise AttributeError(name)

    def __setattr__(self, name, value):
        if name.startswith("_"):
            object.__setattr__(self, name, value)
            return
        raise AttributeError(f"set a key of a section (case.deck.aperture_y_mm = 7), not {name}")

    def __getitem__(self, field):
        section, key = field.split(".", 1)
        return getattr(_Section(self, section), key)

    def __setitem__(self, field, value):
        section, key = field.split(".", 1)
        setattr(_Section(self, section), key, value)

    def __dir__(self):
        return list(_SECTIONS) + ["write", "to_toml", "validate", "to_dict", "path", "copy"]

    def _check(self, k, value):
        field = k["field"]
        kind = k["kind"]
        if kind == "string":
            if not isinstance(value, str):
                raise InputError(f"{field} = {value!r}: allowed a string", field, repr(value), "a string")
            return value
        if kind == "number_array":
            values = [self._check(dict(k, kind="number", field=f"{field}[{i}]"), v) for i, v in enumerate(value)]
            if not values:
                raise InputError(f"{field} = []: allowed a non-empty array", field, "[]", "a non-empty array")
            return values
        if kind == "integer":
            if isinstance(value, bool) or int(value) != value:
                raise InputError(f"{field} = {value!r}: allowed an integer", field, repr(value), "an integer")
            value = int(value)
        else:
            if isinstance(value, bool):
                raise InputError(f"{field} = {value!r}: allowed a number", field, repr(value), "a number")
            value = float(value)
        # A bound set by another key ("[0, deck.length_mm]") is that key's value in this case; where the
        # case leaves that key to its default, the loader checks the bound on write.
        hi_value = None
        if k["hi_key"]:
            s, kk = k["hi_key"].split(".", 1)
            hi_value = self._data.get(s, {}).get(kk)
        checkable = hi_value is not None or not k["hi_key"]
        if not math.isfinite(value) or (checkable and not _in_range(k, value, hi_value)):
            allowed = _range_text(k, hi_value) if checkable else k["range"]
            raise InputError(f"{field} = {_num(value)}: allowed {allowed}", field, _num(value), allowed)
        return value

    def to_toml(self):
        """The case as TOML: the file's own text while nothing was changed, else the keys written anew."""
        if self._source is not None:
            return self._source
        return _toml.dumps(self._data)

    def validate(self):
        """Checks the case with the loader (`sift simulate`'s checks); returns what it derived (time step,
        segments, ...). InputError when the case is not valid."""
        return _sift.check_case(self.to_toml(), self.path or "<case>")

    def write(self, path):
        """Writes the case to `path` (TOML) after validate(); the case's path becomes `path`."""
        text = self.to_toml()
        _sift.check_case(text, str(path))
        tmp = f"{path}.tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
        object.__setattr__(self, "path", str(path))

    def copy(self):
        return Case(json.loads(json.dumps(self._data)), self.path, self._source)

    def to_dict(self):
        return json.loads(json.dumps(self._data))

    def __repr__(self):
        name = self._data.get("deck", {}).get("name", "")
        return f"<sift.Case {name!r} from {self.path}>"


def load_case(path):
    """Reads and validates a case file as `sift simulate` does (InputError for a bad one)."""
    info = _sift.load_case(str(path))
    text = info["source_text"]
    return Case(tomllib.loads(text), str(path), text)


def _case_text(case):
    """(text, origin) of a case given as a Case or a path."""
    if isinstance(case, Case):
        return case.to_toml(), case.path or "<case>"
    info = _sift.load_case(str(case))
    return info["source_text"], str(case)


# ---- runs ----------------------------------------------------------------------------------------------
_ATTEMPT_OUTCOMES = np.array(["failure", "pass", "open"])
_ATTEMPT_KINDS = np.array(["landing", "crossing", "unknown"])
_OUTFLOW_KINDS = np.array(["undersize", "oversize"])


class Snapshots:
    """The snapshot frames of a run file (/particles/deck, docs/run-file.md), loaded lazily: `times`,
    `steps` and `counts` are the frame index, read when the object is made; `snapshots[i]` reads frame i
    (negative indices count from the end) as a dict of numpy arrays: position and velocity (n x 3, m and
    m/s, deck frame), diameter (m), size_class, id, with its step and time_s. Iterating reads one frame at
    a time, so a long run's frames never need to be in memory together."""

    def __init__(self, path):
        self.path = path
        index = _sift.snapshot_index(path)
        self.times = index["time_s"]
        self.steps = index["step"]
        self.counts = index["count"]

    def __len__(self):
        return len(self.times)

    def __getitem__(self, i):
        n = len(self)
        if not isinstance(i, (int, np.integer)):
            raise TypeError("a snapshot index is an integer")
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(f"snapshot frame {i} of {n}")
        return _sift.snapshot_frame(self.path, int(i))

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def at(self, time_s):
        """The frame nearest a simulated time (s)."""
        if len(self) == 0:
            raise IndexError("the run file has no snapshot frame")
        return self[int(np.argmin(np.abs(self.times - time_s)))]

    def __repr__(self):
        return f"<sift.Snapshots {len(self)} frames of {self.path}>"


class Run:
    """One run file, read as `sift attempts` reads it: `json` is the document `sift attempts --json`
    prints, `classes` its per-class summary (a DataFrame with pandas, else a numpy structured array), the
    bed per deck segment (`bed`, docs/physics.md "Bed quantities"), and the event tables (attempts,
    outflow, feed) and the snapshot frames (`snapshots`) are read when first asked for."""

    _SCALARS = ["diameter_mm", "fed_count", "fed_mass_kg", "passed_count", "passed_mass_kg", "leaving_count",
                "leaving_mass_kg", "percent_passing", "percent_passing_ci_low", "percent_passing_ci_high",
                "passing_dispersion", "attempts", "passes", "p_per_attempt", "p_per_attempt_ci_low",
                "p_per_attempt_ci_high", "p_dispersion", "life_table_particles", "constant_hazard_p_value",
                "mean_attempts_to_pass", "geometric_law_p_value", "attempts_per_m", "attempts_per_m_ci_low",
                "attempts_per_m_ci_high", "mean_residence_time_s", "landings", "p_landing", "p_landing_ci_low",
                "p_landing_ci_high", "landings_per_m", "landings_per_m_ci_low", "landings_per_m_ci_high",
                "crossings", "p_crossing", "p_crossing_ci_low", "p_crossing_ci_high", "crossings_per_m",
                "crossings_per_m_ci_low", "crossings_per_m_ci_high"]

    def __init__(self, path, document, summary=False):
        self.path = path
        self.json = document
        self._tables = {}
        self._summary = summary

    def __getattr__(self, name):
        if name.startswith("_") or name not in self.json:
            raise AttributeError(name)
        return self.json[name]

    @property
    def case(self):
        """The case the run was made with (its echo in the run file)."""
        text = self.json["case_toml"]
        return Case(tomllib.loads(text), None, text)

    def class_array(self):
        """The per-class summary as a numpy structured array (null statistics as NaN)."""
        rows = self.json["classes"]
        dtype = [(k, "f8") for k in self._SCALARS]
        out = np.zeros(len(rows), dtype=dtype)
        for i, r in enumerate(rows):
            for k in self._SCALARS:
                v = r.get(k)
                out[k][i] = np.nan if v is None else v
        return out

    @property
    def classes(self):
        pd = _pandas()
        a = self.class_array()
        return pd.DataFrame(a) if pd else a

    def events(self, table):
        """One event table ("attempts", "outflow" or "feed") as a numpy structured array."""
        if self._summary:
            raise InputError(f"{self.path} = a summary: allowed a run file (a summary keeps no event tables)",
                             self.path, "a summary", "a run file (a summary keeps no event tables)")
        if table not in self._tables:
            cols = _sift.read_events(self.path, table)
            n = len(cols["time_s"])
            dtype = [(k, v.dtype) for k, v in cols.items()]
            a = np.zeros(n, dtype=dtype)
            for k, v in cols.items():
                a[k] = v
            self._tables[table] = a
        return self._tables[table]

    def frame(self, table):
        """One event table as a DataFrame (needs pandas), with outcome / kind spelled out."""
        pd = _pandas()
        if pd is None:
            raise RuntimeFailure("pandas is not installed: use Run.events() for numpy arrays")
        df = pd.DataFrame(self.events(table))
        if table == "attempts":
            df["outcome"] = pd.Categorical(_ATTEMPT_OUTCOMES[df["outcome"].to_numpy()], categories=_ATTEMPT_OUTCOMES)
            df["kind"] = pd.Categorical(_ATTEMPT_KINDS[df["kind"].to_numpy()], categories=_ATTEMPT_KINDS)
        if table == "outflow":
            df["kind"] = pd.Categorical(_OUTFLOW_KINDS[df["kind"].to_numpy()], categories=_OUTFLOW_KINDS)
        return df

    @property
    def snapshots(self):
        """The run's snapshot frames (Snapshots), read lazily: a summary keeps none."""
        if self._summary:
            raise InputError(f"{self.path} = a summary: allowed a run file (a summary keeps no snapshots)",
                             self.path, "a summary", "a run file (a summary keeps no snapshots)")
        if "snapshots" not in self._tables:
            self._tables["snapshots"] = Snapshots(self.path)
        return self._tables["snapshots"]

    @property
    def bed(self):
        """The bed over the steady window per deck segment (the "bed" object of `sift attempts --json`): a
        DataFrame with pandas (one row per segment), else the dict. Empty for a summary written before it."""
        b = self.json.get("bed", {})
        pd = _pandas()
        if pd is None:
            return b
        cols = {k: v for k, v in b.items() if isinstance(v, list)}
        return pd.DataFrame({k: [np.nan if x is None else x for x in v] for k, v in cols.items()})

    @property
    def attempts(self):
        return self.frame("attempts") if _pandas() else self.events("attempts")

    @property
    def outflow(self):
        return self.frame("outflow") if _pandas() else self.events("outflow")

    @property
    def feed(self):
        return self.frame("feed") if _pandas() else self.events("feed")

    def __repr__(self):
        return f"<sift.Run {self.json.get('design')!r} {self.path}: {len(self.json['classes'])} classes>"


def last_checkpoint_time(path):
    """The simulated time of a run file's last checkpoint (0 when it has none), without reading its tables:
    where `simulate(..., resume=True)` continues from."""
    return _sift.last_checkpoint_time(str(path))


def read_run(path, steady_from=None):
    """Reads a run file as `sift attempts RUN.h5 [--steady-from S]` does; a study's or an exploration's
    summary (summaries/NAME.json, the same document) is read as it is, without event tables."""
    path = str(path)
    if path.endswith(".json"):
        if steady_from is not None:
            raise InputError("--steady-from = given: allowed only with a run file (a summary has no tables)",
                             "--steady-from", str(steady_from), "only with a run file (a summary has no tables)")
        with open(path, encoding="utf-8") as f:
            return Run(path, json.load(f), summary=True)
    return Run(path, json.loads(_sift.read_run_json(path, steady_from)))


# ---- fits and predictions ------------------------------------------------------------------------------
def conveying_speed(amplitude_mm, frequency_hz, angle_deg, incline_deg, friction=0.25, distance_m=0.57):
    """The bed's mean speed (m/s) over `distance_m` of deck by the conveying law of `shape-conveyed`
    (docs/models.md, "Operating conditions"): a point mass released at rest on a deck inclined at
    `incline_deg` that moves by `amplitude_mm` sin(2 pi f t) along a line at `angle_deg` to it, with the
    effective friction `friction` (the model's bed_friction; 0.25 by default). 0 when the mass never gets
    there (a stalled bed)."""
    return conveying_motion(amplitude_mm, frequency_hz, angle_deg, incline_deg, friction, distance_m)["speed_m_s"]


def conveying_motion(amplitude_mm, frequency_hz, angle_deg, incline_deg, friction=0.25, distance_m=0.57):
    """The conveying law's motion, as `conveying_speed` runs it: a dict of `speed_m_s`, `impacts_per_s`
    (landings per second over the last whole cycles: the frequency while the mass is thrown once a cycle,
    fewer beyond the normal throw number sqrt(1 + pi^2) = 3.30, 0 when it never leaves the plate),
    `flight_fraction` (of the time in the air over those cycles), `impact_speed_m_s` (the landings' mean
    closing speed along the deck normal, 0 when it never lands), `landing_angle_deg`, `slip_per_m` and
    `normal_throw_number`."""
    return dict(_sift.conveying_motion(float(amplitude_mm), float(frequency_hz), float(angle_deg),
                                       float(incline_deg), float(friction), float(distance_m)))


def list_models():
    """The models `sift fit --list-models` lists, with their parameters."""
    return _sift.list_models()


def _path_list(data):
    if isinstance(data, (str, os.PathLike)):
        return [str(data)]
    return [str(p) for p in data]


class Fit:
    """A calibrated model: what `sift fit --json` prints (`json`) and the fit file it writes (`file`)."""

    def __init__(self, file_document, path=None):
        self.file = file_document
        self.path = path

    @property
    def json(self):
        return {k: v for k, v in self.file.items() if k not in ("data", "sift_version")}

    def __getattr__(self, name):
        if name.startswith("_") or name not in self.file:
            raise AttributeError(name)
        return self.file[name]

    @property
    def values(self):
        """name -> fitted value (SI)."""
        return {n: p["value"] for n, p in self.file["parameters"].items()}

    @property
    def intervals(self):
        """name -> (low, high) of the fit's confidence interval (None where undefined)."""
        return {n: (p["ci_low"], p["ci_high"]) for n, p in self.file["parameters"].items()}

    def write(self, path):
        tmp = f"{path}.tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(json.dumps(self.file, indent=2) + "\n")
        os.replace(tmp, path)
        self.path = str(path)

    def predict(self, designs=None, case=None, bands=False, attempts=False):
        """Predicts designs as `sift predict FIT.json CASE` does, many at once.

        `case`: the case (Case or path) that gives the feed, the segments and every design key not in
        `designs`. `designs`: None (the case's own design), or columns of the keys `sift predict --vary`
        sweeps, design keys and the feed rate ("aperture_y_mm" or "deck.aperture_y_mm", "rate_kg_s", in
        the key's unit), as a
        dict of arrays or a DataFrame. `bands`: also the fit's intervals (slower: the delta method costs
        2k + 1 predictions per design). `attempts`: also what the model says a DEM run would count per
        class (`attempts_per_m`, `p_per_attempt`, and for a model that tells the kinds apart
        `landings_per_m`, `crossings_per_m`, `p_landing`, `p_crossing`: `sift predict --json`'s keys),
        one more model evaluation per design; an error for a model without an attempt rate.
        Returns a Prediction."""
        if case is None:
            raise InputError("case = (missing): allowed a case (sift.Case or a path) for the feed and design",
                             "case", "(missing)", "a case (sift.Case or a path) for the feed and design")
        text, origin = _case_text(case)
        columns = {}
        index = None
        if designs is not None:
            pd = _pandas()
            if pd is not None and isinstance(designs, pd.DataFrame):
                index = designs.index
                items = designs.items()
            else:
                items = dict(designs).items()
            for name, values in items:
                columns[str(name)] = np.ascontiguousarray(np.atleast_1d(np.asarray(values, dtype=np.float64)))
        fit_text = json.dumps(self.file)
        result = _sift.predict(fit_text, self.path or "<fit>", text, origin, columns, bands, attempts)
        return Prediction(result, columns, index)

    def __repr__(self):
        return f"<sift.Fit {self.file['model']}: R^2 {self.file.get('r2')}, AIC {self.file.get('aic')}>"


class Prediction:
    """Predicted passings of n designs: `percent_passing` (n x classes), `d50_mm`, `ep_mm`,
    `imperfection`, ... (length n), and with bands their `_ci_low` / `_ci_high`; with attempts
    `attempts_per_m`, `p_per_attempt` (n x classes) and the kinds' where the model has them; `frame()` as a
    DataFrame."""

    def __init__(self, result, columns, index=None):
        self._r = result
        self.designs = columns
        self._index = index

    def __getattr__(self, name):
        if name.startswith("_") or name not in self._r:
            raise AttributeError(name)
        return self._r[name]

    def __len__(self):
        return len(self._r["d50_mm"])

    def keys(self):
        return self._r.keys()

    def frame(self):
        """One row per design: its design columns, the partition figures, % passing per class."""
        pd = _pandas()
        if pd is None:
            raise RuntimeFailure("pandas is not installed: use the Prediction's arrays")
        cols = dict(self.designs)
        for k in ("d50_mm", "d25_mm", "d75_mm", "ep_mm", "imperfection", "sharpness"):
            cols[k] = self._r[k]
        for j, d in enumerate(self._r["diameter_mm"]):
            cols[f"passing_{d:g}mm"] = self._r["percent_passing"][:, j]
            if self._r["intervals"]:
                cols[f"passing_{d:g}mm_ci_low"] = self._r["percent_passing_ci_low"][:, j]
                cols[f"passing_{d:g}mm_ci_high"] = self._r["percent_passing_ci_high"][:, j]
            for key in ("attempts_per_m", "p_per_attempt", "landings_per_m", "crossings_per_m", "p_landing",
                        "p_crossing"):
                if key in self._r:
                    cols[f"{key}_{d:g}mm"] = self._r[key][:, j]
        return pd.DataFrame(cols, index=self._index)


def fit(data, model, output=None, along_deck=False, p_attempt=False, overall=True, leave_one_out=True,
        global_="direct-l", attempts_per_m=False, attempt_kinds=False):
    """Calibrates `model` to `data` as `sift fit DATA... --model MODEL` does: run files, measured CSV,
    probe JSON, or study summaries (summaries/NAME.json). With `output` the fit file is written there
    (its sources relative to it, as `sift fit -o` writes them). `attempt_kinds`: as --attempt-kinds.
    Returns a Fit."""
    paths = _path_list(data)
    _, file_text = _sift.fit(paths, model, overall, along_deck, p_attempt, attempts_per_m, leave_one_out, global_,
                             str(output) if output else "", attempt_kinds)
    f = Fit(json.loads(file_text))
    if output:
        f.write(output)
    return f


def load_fit(path):
    """A fit file that `sift fit` (or sift.fit) wrote."""
    with open(path, encoding="utf-8") as fh:
        try:
            document = json.load(fh)
        except json.JSONDecodeError as e:
            raise InputError(f"fit file = {path}: allowed a JSON document ({e})", "fit file", str(path),
                             "a JSON document") from None
    return Fit(document, str(path))


# ---- simulations and workflows -------------------------------------------------------------------------
def simulate(case, out, threads=None, end_time=None, resume=False, progress=None, seed=None):
    """Runs the DEM of `case` (Case or path) into the run file `out`, as `sift simulate CASE -o OUT` does,
    in this process with the GIL released.

    `progress(p)`: called every 0.01 s of simulated time with a dict (time_s, end_time_s, on_deck,
    passed, oversize, fed). Ctrl-C (KeyboardInterrupt), or any exception the callback raises, stops the
    run at its next checkpoint, once that is published: the run file is whole and `resume=True` continues
    it to the result of an uninterrupted run. A second Ctrl-C stops at once (the run file then holds the
    checkpoint before). Returns a dict: run_file, time_s, wall_s, threads, resumed_from_s."""
    text, origin = _case_text(case)
    return _sift.simulate(text, origin, str(out), int(threads or 0), end_time, seed, bool(resume), progress)


def study(study_file, out, concurrent=None, no_run=False, progress_every=30.0, log=None):
    """`sift study STUDY -o OUT`: its runs as `sift simulate` children of executable(), then the analysis.
    `log(line)` receives the progress lines (None: stderr). Returns what it wrote (dir, runs, models)."""
    return _sift.study(str(study_file), str(out), -1 if concurrent is None else int(concurrent), bool(no_run),
                       float(progress_every), executable(), os.environ.get("SIFT_GNUPLOT", ""), log)


def explore(space_file, out, threads=0, progress_every=30.0, log=None):
    """`sift explore SPACE -o OUT`: returns the rounds document (`sift explore --json`)."""
    return json.loads(_sift.explore(str(space_file), str(out), int(threads), float(progress_every),
                                    executable(), log))


def optimize(goal_file, output=None, verify=False, verify_end_time=None, threads=None, log=None):
    """`sift optimize GOAL [-o OUTPUT] [--verify]`: returns the document `sift optimize --json` prints."""
    return json.loads(_sift.optimize(str(goal_file), str(output) if output else "", bool(verify),
                                     verify_end_time, threads, executable(), log))


def report(runs, output, fits=(), pdf=False, csv_dir=None):
    """`sift report RUNS... [--fit FIT...] -o OUTPUT`: returns the files written (html, pdfs, csvs)."""
    return _sift.report(_path_list(runs), _path_list(fits), str(output), bool(pdf), str(csv_dir) if csv_dir else "",
                        os.environ.get("SIFT_GNUPLOT", ""))


def passage(case, diameters_mm, trials=1000, seed=None, threads=0, max_attempts=20, max_time_s=1.0,
            static_deck=False, vertical=False):
    """`sift passage CASE --diameters-mm ... --json`: the passage probe, run by executable() (its results
    document). InputError / RuntimeFailure as the command's exit status says."""
    path = case.path if isinstance(case, Case) else str(case)
    if isinstance(case, Case) and (case._source is None or path is None):
        raise InputError("case = (unsaved): allowed a case written to a file (case.write(path))", "case",
                         "(unsaved)", "a case written to a file (case.write(path))")
    args = [executable(), "passage", path, "--json", "--trials", str(int(trials)),
            "--threads", str(int(threads)), "--max-attempts", str(int(max_attempts)),
            "--max-time-s", repr(float(max_time_s)),
            "--diameters-mm", ",".join(repr(float(d)) for d in np.atleast_1d(diameters_mm))]
    if seed is not None:
        args += ["--seed", str(int(seed))]
    if static_deck:
        args.append("--static")
    if vertical:
        args.append("--vertical")
    proc = subprocess.run(args, capture_output=True, text=True)
    if proc.returncode != 0:
        message = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else f"exit {proc.returncode}"
        message = message.removeprefix("sift: error: ").removeprefix("sift: failure: ")
        if proc.returncode == 2:
            field, _, rest = message.partition(" = ")
            value, _, allowed = rest.partition(": allowed ")
            raise InputError(message, field, value, allowed)
        raise RuntimeFailure(message)
    return json.loads(proc.stdout)
