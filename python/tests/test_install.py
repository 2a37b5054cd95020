"""The documented install (`cmake --install BUILD --component python`), into a scratch prefix: the
installed package imports and names the installed sift binary."""

import os
import pathlib
import subprocess
import sys

import pytest

import sift


def test_install_component(tmp_path):
    build = pathlib.Path(sift._sift.__file__).resolve().parents[2]
    if not (build / "CMakeCache.txt").exists():
        pytest.skip("sift is not imported from a build tree")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(build), "--component", "python", "--prefix", str(prefix)],
                   check=True, capture_output=True)
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "dist-packages"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "SIFT_EXECUTABLE")}
    env["PYTHONPATH"] = str(site)
    p = subprocess.run([sys.executable, "-c", "import sift; print(sift.__file__); print(sift.executable())"],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    where, exe = p.stdout.split()
    assert pathlib.Path(where).is_relative_to(site)
    assert exe == str(prefix / "bin" / "sift")
    assert subprocess.run([exe, "--help"], capture_output=True).returncode == 0
