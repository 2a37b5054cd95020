"""study, explore, optimize, report and passage: the library functions of the commands, with the runs
as children of sift.executable(); the same files and documents as the command line's."""

import json
import os
import shutil

import pytest

import sift
from conftest import REPO, cli_json, run_cli, slot_case_text, tiny_case_text

STUDY = """[study]
name = "tiny-study"
concurrent_runs = 2
threads_per_run = 1
models = ["geometric-constant", "shape-constant"]

[[runs]]
case = "tiny.toml"
seeds = [7, 8]

[[runs]]
case = "slot.toml"
"""

SPACE = """[explore]
model = "exponent-constant"
case = "tiny.toml"
data = ["d.csv"]
budget_runs = 2
target_width_pp = 0.01
end_time_s = 0.3
steady_from_s = 0.1

[candidates]
designs = [{aperture_x_mm = 3.5, aperture_y_mm = 5.25},
           {aperture_x_mm = 5.25, aperture_y_mm = 3.5},
           {aperture_x_mm = 3.5, aperture_y_mm = 10.5, bar_x_mm = 3, bar_y_mm = 9}]
"""


def test_executable_is_overridable(monkeypatch, exe):
    assert os.access(exe, os.X_OK)
    monkeypatch.setenv("SIFT_EXECUTABLE", "/opt/other/sift")
    assert sift.executable() == "/opt/other/sift"


def test_study_is_the_commands(exe, tmp_path):
    (tmp_path / "tiny.toml").write_text(tiny_case_text())
    # the slot made with the Case API: the same file as the C++ study tests' (tests/e2e/tiny_study.hpp)
    slot = sift.load_case(tmp_path / "tiny.toml")
    slot.deck.name = "tiny-ay7"
    slot.deck.aperture_y_mm = 7
    slot.deck.bar_y_mm = 6.0
    slot.deck.length_mm = 65
    slot.write(tmp_path / "slot.toml")
    assert sift.load_case(tmp_path / "slot.toml").to_dict() == sift.Case(
        __import__("tomllib").loads(slot_case_text())).to_dict()
    (tmp_path / "study.toml").write_text(STUDY)
    lines = []
    out = sift.study(tmp_path / "study.toml", tmp_path / "py", progress_every=1, log=lines.append)
    assert out["analysed"] and out["runs"] == 3 and out["models"] == 2
    assert lines, "the progress lines go to the callback"
    run_cli(exe, "study", "study.toml", "-o", "cli", cwd=tmp_path)
    assert (tmp_path / "py" / "study.csv").read_text() == (tmp_path / "cli" / "study.csv").read_text()
    for model in ("geometric-constant", "shape-constant"):
        a = json.loads((tmp_path / "py" / "fits" / f"{model}.json").read_text())
        b = json.loads((tmp_path / "cli" / "fits" / f"{model}.json").read_text())
        assert a["parameters"] == b["parameters"]
    # the study's summaries are what sift.fit reads
    f = sift.fit(sorted((tmp_path / "py" / "summaries").glob("*.json")), model="shape-constant")
    assert f.n_points > 0


def _without_wall(doc):
    for r in doc["rounds"]:
        if "run" in r:
            r["run"].pop("wall_s", None)
    doc.pop("wall_s", None)
    return doc


def test_explore_is_the_commands(exe, tmp_path):
    (tmp_path / "tiny.toml").write_text(tiny_case_text())
    (tmp_path / "space.toml").write_text(SPACE)
    run_cli(exe, "predict", "--model", "shape-constant", "--param", "exponent=1.5", "--param",
            "shape_sensitivity=0.8", "--param", "attempts_per_m=300", "tiny.toml", "--vary",
            "aperture_y_mm=3.5:7:2", "--csv", "d.csv", "--csv-fed", "3000", cwd=tmp_path)
    py = sift.explore(tmp_path / "space.toml", tmp_path / "py", threads=1, log=lambda line: None)
    cli = cli_json(exe, "explore", "space.toml", "-o", "cli", "--threads", "1", "--json", cwd=tmp_path)
    assert py["runs"] == 2 and len(py["rounds"]) == 3
    assert _without_wall(py)["rounds"][-1]["fit"] == _without_wall(cli)["rounds"][-1]["fit"]
    assert [r.get("chosen") for r in py["rounds"]] == [r.get("chosen") for r in cli["rounds"]]


def test_optimize_is_the_commands(exe, tmp_path):
    goal = REPO / "data" / "goals" / "cut-3mm.toml"
    py = sift.optimize(goal, output=tmp_path / "py.toml")
    cli = cli_json(exe, "optimize", goal, "-o", tmp_path / "cli.toml", "--json")
    for d in (py, cli):
        d.pop("total_wall_s", None)
        d.pop("design_file", None)
        d.pop("wall_s", None)
    assert py == cli
    design = sift.load_case(tmp_path / "py.toml")
    assert design.deck.aperture_x_mm == 3.5  # the goal keeps a_x


def test_report(exe, tiny_run, tmp_path):
    files = sift.report([tiny_run[0]], tmp_path / "r.html", csv_dir=tmp_path / "csv")
    assert files["html"] == str(tmp_path / "r.html") and (tmp_path / "r.html").stat().st_size > 0
    assert files["figures"] > 0 and files["csvs"]
    _, _, err = run_cli(exe, "report", tiny_run[0], "-o", tmp_path / "cli.html")
    assert f"{files['figures']} figures" in err


def test_report_without_gnuplot_is_a_runtime_failure(monkeypatch, tiny_run, tmp_path):
    monkeypatch.setenv("SIFT_GNUPLOT", str(tmp_path / "no-gnuplot"))
    with pytest.raises(sift.RuntimeFailure) as e:
        sift.report([tiny_run[0]], tmp_path / "r.html")
    assert isinstance(e.value, RuntimeError)


def test_passage_is_the_commands(exe, tiny):
    py = sift.passage(tiny, [2.0, 3.0], trials=40, seed=3, threads=1)
    cli = cli_json(exe, "passage", tiny, "--diameters-mm", "2,3", "--trials", "40", "--seed", "3", "--threads",
                   "1", "--json")
    for d in (py, cli):
        d.pop("wall_s", None)
    assert py == cli
    with pytest.raises(sift.InputError) as e:
        sift.passage(tiny, [0.0])
    assert e.value.field == "--diameters-mm"


def test_workflow_errors(tmp_path):
    with pytest.raises(sift.InputError):
        sift.study(tmp_path / "missing.toml", tmp_path / "o")
    (tmp_path / "bad.toml").write_text('[study]\nname = "x"\n')
    with pytest.raises(sift.InputError) as e:
        sift.study(tmp_path / "bad.toml", tmp_path / "o")
    assert e.value.field == "[[runs]]"
    with pytest.raises(sift.InputError):
        sift.optimize(tmp_path / "missing.toml")
