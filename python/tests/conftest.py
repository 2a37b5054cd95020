"""Fixtures of the Python package's tests: the sift executable the tests compare with, the tiny case of
the C++ end-to-end tests (tests/e2e/tiny_case.hpp, read from there so that both suites run one case), and
one tiny run shared by the tests that only read it."""

import json
import os
import pathlib
import re
import subprocess

import pytest

import sift

REPO = pathlib.Path(__file__).resolve().parents[2]


def tiny_case_text():
    header = (REPO / "tests" / "e2e" / "tiny_case.hpp").read_text()
    return re.search(r'kTinyCase = R"\((.*?)\)";', header, re.S).group(1)


def slot_case_text():
    # The 7 mm slot of tests/e2e/tiny_study.hpp.
    s = tiny_case_text()
    for a, b in [('name = "tiny"', 'name = "tiny-ay7"'), ("aperture_y_mm = 3.5", "aperture_y_mm = 7"),
                 ("bar_y_mm = 3.0", "bar_y_mm = 6.0"), ("length_mm = 52", "length_mm = 65")]:
        s = s.replace(a, b)
    return s


@pytest.fixture(scope="session")
def exe():
    return sift.executable()


def run_cli(exe, *args, cwd=None, check=True):
    """`sift ARGS...`: (exit status, stdout, stderr)."""
    p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    if check and p.returncode != 0:
        raise AssertionError(f"sift {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p.returncode, p.stdout, p.stderr


def cli_json(exe, *args, cwd=None):
    return json.loads(run_cli(exe, *args, cwd=cwd)[1])


@pytest.fixture()
def tiny(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(tiny_case_text())
    return path


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """The tiny case run once from Python on 1 thread (its run file and its case file)."""
    d = tmp_path_factory.mktemp("tiny_run")
    case = d / "tiny.toml"
    case.write_text(tiny_case_text())
    sift.simulate(case, d / "tiny.h5", threads=1)
    return d / "tiny.h5", case


@pytest.fixture(scope="session")
def summaries():
    """The committed study's summaries (data/studies/aperture-shape/summaries), first seeds."""
    folder = REPO / "data" / "studies" / "aperture-shape" / "summaries"
    return sorted(str(p) for p in folder.glob("*-seed1.json"))


def pytest_configure(config):
    os.environ.setdefault("MPLBACKEND", "Agg")
