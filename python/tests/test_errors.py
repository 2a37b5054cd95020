"""Errors: the library's InputError is sift.InputError (a ValueError) with the command's exit-2 message,
its RuntimeFailure is sift.RuntimeFailure (a RuntimeError)."""

import pytest

import sift
from conftest import run_cli


def _cli_error(exe, *args, cwd=None):
    code, _, err = run_cli(exe, *args, cwd=cwd, check=False)
    assert code == 2, err
    return err.strip().splitlines()[-1].removeprefix("sift: error: ")


def test_classes():
    assert issubclass(sift.InputError, ValueError)
    assert issubclass(sift.RuntimeFailure, RuntimeError)
    assert not issubclass(sift.InputError, sift.RuntimeFailure)


def test_fit_message_is_the_commands(exe, summaries):
    with pytest.raises(sift.InputError) as e:
        sift.fit(summaries, model="no-such-model")
    assert str(e.value) == _cli_error(exe, "fit", *summaries, "--model", "no-such-model", "-o", "/dev/null")
    assert e.value.field == "--model" and e.value.value == "no-such-model"
    assert "shape-constant" in e.value.allowed


def test_study_message_is_the_commands(exe, tmp_path):
    (tmp_path / "bad.toml").write_text('[study]\nname = "x"\n[[runs]]\ncase = "nope.toml"\n')
    with pytest.raises(sift.InputError) as e:
        sift.study(tmp_path / "bad.toml", tmp_path / "o")
    assert e.value.field.startswith("runs[0].case")
    assert str(e.value) == _cli_error(exe, "study", tmp_path / "bad.toml", "-o", tmp_path / "o2")


def test_run_file_message_is_the_commands(exe, tmp_path):
    with pytest.raises(sift.InputError) as e:
        sift.read_run(tmp_path / "missing.h5")
    assert str(e.value) == _cli_error(exe, "attempts", tmp_path / "missing.h5")


def test_runtime_failure_of_a_failed_run(tmp_path, monkeypatch):
    # a study whose runs cannot start: the workflow's RuntimeFailure (exit status 1 on the command line)
    from conftest import tiny_case_text
    (tmp_path / "tiny.toml").write_text(tiny_case_text())
    (tmp_path / "s.toml").write_text('[study]\nname = "x"\nmodels = ["geometric-constant"]\n'
                                     '[[runs]]\ncase = "tiny.toml"\n')
    monkeypatch.setenv("SIFT_EXECUTABLE", str(tmp_path / "no-such-sift"))
    with pytest.raises(sift.RuntimeFailure):
        sift.study(tmp_path / "s.toml", tmp_path / "o", log=lambda line: None)
