"""Fits and predictions: the same numbers as `sift fit --json` and `sift predict --json`, vectorised
predictions over many designs, and their speed."""

import json
import time

import numpy as np
import pandas as pd
import pytest

import sift
from conftest import REPO, cli_json

MODEL = "shape-constant"
BASE = REPO / "data" / "cases" / "base.toml"


@pytest.fixture(scope="module")
def fitted(summaries, tmp_path_factory):
    out = tmp_path_factory.mktemp("fit") / "fit.json"
    return sift.fit(summaries, model=MODEL, output=out), out


def test_list_models():
    names = [m["name"] for m in sift.list_models()]
    assert MODEL in names and len(names) == len(set(names))


def test_fit_is_the_commands(exe, fitted, summaries, tmp_path):
    f, _ = fitted
    cli = cli_json(exe, "fit", *summaries, "--model", MODEL, "-o", tmp_path / "cli.json", "--json")
    assert f.json == cli
    assert f.model == MODEL
    assert set(f.values) == set(cli["parameters"])
    for name, (lo, hi) in f.intervals.items():
        assert lo <= f.values[name] <= hi
    assert f.aic == cli["aic"]
    assert [l["design"] for l in f.leave_one_out] == [l["design"] for l in cli["leave_one_out"]]
    assert len(f.leave_one_out) == len(summaries)


def test_fit_file_reads_back(fitted):
    f, path = fitted
    again = sift.load_fit(path)
    assert again.file == json.loads(path.read_text())
    assert again.values == f.values


def test_predict_is_the_commands(exe, fitted):
    f, path = fitted
    cli = cli_json(exe, "predict", path, BASE, "--json")
    p = f.predict(case=BASE, bands=True)
    assert len(p) == 1 and p.intervals
    for k, c in enumerate(cli["classes"]):
        assert p.percent_passing[0, k] == pytest.approx(c["percent_passing"], rel=1e-12, abs=1e-12)
        assert p.percent_passing_ci_low[0, k] == pytest.approx(c["percent_passing_ci_low"], rel=1e-12, abs=1e-12)
        assert p.percent_passing_ci_high[0, k] == pytest.approx(c["percent_passing_ci_high"], rel=1e-12, abs=1e-12)
    for key in ("d50_mm", "ep_mm", "imperfection", "d50_mm_ci_low", "d50_mm_ci_high"):
        assert getattr(p, key)[0] == pytest.approx(cli[key], rel=1e-12)
    assert p.parameters == cli["parameters"]


def test_predict_sweep_is_the_commands(exe, fitted):
    f, path = fitted
    cli = cli_json(exe, "predict", path, BASE, "--json", "--vary", "aperture_y_mm=3:9:7")
    p = f.predict({"deck.aperture_y_mm": np.linspace(3, 9, 7)}, case=BASE, bands=True)
    for i, row in enumerate(cli["sweep"]):
        assert p.d50_mm[i] == pytest.approx(row["d50_mm"], rel=1e-12)
        assert [c["percent_passing"] for c in row["classes"]] == pytest.approx(list(p.percent_passing[i]), rel=1e-12)
        assert p.d50_mm_ci_high[i] == pytest.approx(row["d50_mm_ci_high"], rel=1e-12)
    # a longer slot passes more of every class below it
    assert np.all(np.diff(p.percent_passing[:, 0]) >= 0)


def test_predict_sweeps_the_feed_rate_as_the_command(exe):
    # The operating study's fit: its bed depth follows the feed rate per width.
    path = REPO / "data" / "studies" / "operating-space" / "fits" / "shape-conveyed.json"
    f = sift.load_fit(path)
    cli = cli_json(exe, "predict", path, BASE, "--json", "--vary", "rate_kg_s=0.05:0.6:3")
    p = f.predict({"feed.rate_kg_s": np.linspace(0.05, 0.6, 3)}, case=BASE)
    for i, row in enumerate(cli["sweep"]):
        assert [c["percent_passing"] for c in row["classes"]] == pytest.approx(list(p.percent_passing[i]), rel=1e-12)
    assert np.max(np.abs(p.percent_passing[2] - p.percent_passing[0])) > 1.0  # percentage points


def test_predict_gives_the_models_attempts_as_the_command(exe):
    path = REPO / "data" / "studies" / "operating-space" / "fits" / "shape-conveyed.json"
    f = sift.load_fit(path)
    cli = cli_json(exe, "predict", path, BASE, "--json", "--vary", "amplitude_mm=0.5:2:3")
    p = f.predict({"amplitude_mm": np.linspace(0.5, 2, 3)}, case=BASE, attempts=True)
    for i, row in enumerate(cli["sweep"]):
        for k, c in enumerate(row["classes"]):
            for key in ("attempts_per_m", "p_per_attempt", "landings_per_m", "crossings_per_m", "p_landing",
                        "p_crossing"):
                want = np.nan if c[key] is None else c[key]
                assert getattr(p, key)[i, k] == pytest.approx(want, rel=1e-12, abs=1e-15, nan_ok=True), (key, i, k)
    assert "attempts_per_m_1mm" in p.frame()
    assert "attempts_per_m" not in f.predict(case=BASE).keys()  # asked for only


def test_predict_attempts_of_a_model_without_a_rate_is_an_error(fitted):
    f, _ = fitted
    assert f.predict(case=BASE, attempts=True).attempts_per_m.shape == (1, 8)  # a constant rate
    lanes = sift.load_fit(REPO / "data" / "studies" / "operating-space" / "fits" / "shape-lanes.json")
    with pytest.raises(sift.InputError, match="attempts"):  # its attempts are hole encounters
        lanes.predict(case=BASE, attempts=True)


def test_predict_from_a_dataframe(fitted):
    f, _ = fitted
    designs = pd.DataFrame({"aperture_x_mm": [3.5, 7.0, 3.5], "aperture_y_mm": [3.5, 3.5, 7.0]},
                           index=["base", "ax7", "ay7"])
    p = f.predict(designs, case=BASE)
    frame = p.frame()
    assert list(frame.index) == ["base", "ax7", "ay7"]
    one = f.predict({"aperture_x_mm": [7.0], "aperture_y_mm": [3.5]}, case=BASE)
    assert frame.loc["ax7", "d50_mm"] == one.d50_mm[0]
    assert not p.intervals and "percent_passing_ci_low" not in p.keys()


def test_predict_throughput(fitted):
    """10^5 designs in under a second (docs/python.md quotes the measured rate)."""
    f, _ = fitted
    n = 100_000
    rng = np.random.default_rng(1)
    designs = {"aperture_x_mm": rng.uniform(3, 14, n), "aperture_y_mm": rng.uniform(3, 14, n)}
    f.predict({k: v[:10] for k, v in designs.items()}, case=BASE)  # warm: the case read, the model found
    t0 = time.perf_counter()
    p = f.predict(designs, case=BASE)
    elapsed = time.perf_counter() - t0
    print(f"\npredict: {n} designs in {elapsed:.3f} s ({n / elapsed:.3g} designs/s)")
    assert p.percent_passing.shape == (n, 4) or p.percent_passing.shape[0] == n
    assert np.all((p.percent_passing >= 0) & (p.percent_passing <= 100))
    assert elapsed < 1.0


def test_predict_errors(fitted):
    f, _ = fitted
    with pytest.raises(sift.InputError) as e:
        f.predict({"width_mm": [65.0]}, case=BASE)  # not sweepable: a width is whole pitches
    assert e.value.field == "designs"
    with pytest.raises(sift.InputError) as e:
        f.predict({"aperture_y_mm": [3.0, -1.0]}, case=BASE)
    assert e.value.field == "deck.aperture_y_mm" and e.value.value == "-1"
    with pytest.raises(sift.InputError):
        f.predict({"aperture_y_mm": [3.0, 4.0], "aperture_x_mm": [3.0]}, case=BASE)


def test_fit_errors(summaries, tmp_path):
    with pytest.raises(sift.InputError) as e:
        sift.fit(summaries, model="no-such-model")
    assert e.value.field == "--model"
    with pytest.raises(sift.InputError):
        sift.fit([], model=MODEL)
    with pytest.raises(sift.InputError):
        sift.fit([tmp_path / "missing.csv"], model=MODEL)


def test_fit_from_run_files_and_csv_is_the_commands(exe, tiny_run, tmp_path):
    run_file, case = tiny_run
    csv = tmp_path / "d.csv"
    cli_json(exe, "predict", "--model", "shape-constant", "--param", "attempts_per_m=300", case, "--json",
             "--vary", "aperture_y_mm=3.5:7:3", "--csv", csv, "--csv-fed", "3000")
    inputs = [run_file, csv]
    f = sift.fit(inputs, model="geometric-constant", leave_one_out=False)
    cli = cli_json(exe, "fit", *inputs, "--model", "geometric-constant", "--no-leave-one-out", "-o",
                   tmp_path / "cli.json", "--json")
    assert f.json == cli
    assert f.n_points == cli["n_points"] and not f.leave_one_out


def test_attempts_per_metre_term_needs_landing_attempts(summaries):
    with pytest.raises(sift.InputError) as e:
        sift.fit(summaries[:3], model="shape-lanes", attempts_per_m=True, leave_one_out=False)
    assert e.value.field == "--attempts-per-m"
    with pytest.raises(sift.InputError) as e:
        sift.fit(summaries[:3], model="shape-lanes", attempt_kinds=True, leave_one_out=False)
    assert e.value.field == "--attempt-kinds"


def test_conveying_speed_is_the_inclined_plane_on_a_still_deck():
    # a = g (sin 30 - 0.3 cos 30); mean speed over L from rest = L / sqrt(2 L / a); the law steps 128 times
    # a cycle of 20 Hz, so it is within 0.5 % (docs/models.md, "Operating conditions")
    a = 9.81 * (0.5 - 0.3 * np.cos(np.pi / 6))
    assert sift.conveying_speed(0, 20, 45, 30, friction=0.3) == pytest.approx(0.57 / np.sqrt(2 * 0.57 / a), rel=5e-3)
    assert sift.conveying_speed(0, 20, 45, 10, friction=0.3) == 0.0  # tan 10 deg < 0.3: it never moves
    assert sift.conveying_speed(1.0, 20, 45, 15) == pytest.approx(0.271, abs=0.002)  # the base case's bed
    with pytest.raises(sift.InputError) as e:
        sift.conveying_speed(-1, 20, 45, 15)
    assert e.value.field == "amplitude_mm"


def test_conveying_motion_lands_once_a_cycle_and_never_below_a_throw_of_one():
    base = sift.conveying_motion(1.0, 20, 45, 15)
    assert base["speed_m_s"] == sift.conveying_speed(1.0, 20, 45, 15)
    assert base["normal_throw_number"] == pytest.approx(1.18, abs=0.01)
    assert base["impacts_per_s"] == 20.0  # thrown once a cycle (1 < throw number < 4.6)
    assert 0 < base["flight_fraction"] < 1
    assert 0 < base["landing_angle_deg"] < 90
    # a longer flight lands harder: twice the stroke, a larger closing speed
    assert 0 < base["impact_speed_m_s"] < sift.conveying_motion(2.0, 20, 45, 15)["impact_speed_m_s"]
    still = sift.conveying_motion(0.5, 20, 45, 15)  # throw number 0.59: it rides the plate
    assert still["impacts_per_s"] == 0.0 and still["flight_fraction"] == 0.0
    assert still["impact_speed_m_s"] == 0.0
