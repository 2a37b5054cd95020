"""The examples (examples/*.py) run as a user runs them, and what they print holds."""

import os
import re
import subprocess
import sys

import pytest

import sift
from conftest import REPO


def run_example(name, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, str(REPO / "examples" / name), *map(str, args)], capture_output=True,
                       text=True, env=env)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_study_analysis(tmp_path):
    out = run_example("study_analysis.py", "-o", tmp_path)
    for name in ("passing", "p_attempt", "partition"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    rows = [line.split() for line in out.splitlines() if re.match(r"\s+\S+\s+\d+\.\d\d\s+\d+\.\d\d\s", line)]
    assert len(rows) == 7  # the committed study's seven designs
    # the best model by leave-one-design-out cuts within 0.1 mm of the DEM on every design
    for row in rows:
        assert abs(float(row[3]) - float(row[4])) < 0.1, row


def test_design_sweep(tmp_path):
    out = run_example("design_sweep.py", "-o", tmp_path, "--cut-mm", "3")
    assert (tmp_path / "sweep.png").stat().st_size > 10_000
    m = re.search(r"d50 = 3 mm at a_y = ([\d.]+) mm", out)
    assert m, out
    fit = sift.load_fit(REPO / "data" / "studies" / "aperture-shape" / "fits" / "shape-lanes.json")
    p = fit.predict({"aperture_y_mm": [float(m.group(1))]}, case=REPO / "data" / "cases" / "base.toml")
    assert p.d50_mm[0] == pytest.approx(3.0, abs=0.05)
    lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert len(lines) == 46 and "d50_mm" in lines[0]
