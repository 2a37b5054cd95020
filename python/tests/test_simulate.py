"""simulate: the same run as `sift simulate`, progress, interruption at a checkpoint and resume."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import sift
from conftest import cli_json, run_cli


def test_same_run_as_the_command(exe, tiny_run, tmp_path):
    run_file, case = tiny_run
    run_cli(exe, "simulate", case, "-o", tmp_path / "cli.h5", "--threads", "1", "--quiet")
    py = cli_json(exe, "attempts", run_file, "--json")
    cli = cli_json(exe, "attempts", tmp_path / "cli.h5", "--json")
    py.pop("run_file"), cli.pop("run_file")
    assert py == cli


def test_progress_and_result(tiny, tmp_path):
    seen = []
    r = sift.simulate(tiny, tmp_path / "r.h5", threads=1, end_time=0.2, progress=seen.append)
    assert r["time_s"] == pytest.approx(0.2, abs=1e-4)
    assert seen and seen[-1]["time_s"] == pytest.approx(0.2, abs=1e-4)
    assert all(a["time_s"] < b["time_s"] for a, b in zip(seen, seen[1:]))
    assert seen[-1]["fed"] >= seen[-1]["passed"] + seen[-1]["oversize"]
    assert sift.last_checkpoint_time(tmp_path / "r.h5") == pytest.approx(0.2, abs=1e-4)


def test_a_case_object_runs_as_its_file(exe, tiny, tmp_path):
    case = sift.load_case(tiny)
    case.run.seed = 11
    sift.simulate(case, tmp_path / "a.h5", threads=1, end_time=0.1)
    case.write(tmp_path / "seed11.toml")
    run_cli(exe, "simulate", tmp_path / "seed11.toml", "-o", tmp_path / "b.h5", "--threads", "1",
            "--end-time", "0.1", "--quiet")
    a = sift.read_run(tmp_path / "a.h5").json
    b = sift.read_run(tmp_path / "b.h5").json
    assert a["seed"] == 11 and a["classes"] == b["classes"]


def test_interrupt_stops_at_a_checkpoint_and_resumes(exe, tiny_run, tiny, tmp_path):
    out = tmp_path / "cut.h5"
    asked = []

    def stop(p):
        if p["time_s"] >= 0.12:
            asked.append(p["time_s"])
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sift.simulate(tiny, out, threads=1, progress=stop)
    # the checkpoint after the request (every 0.05 s) was published, nothing after it
    cut = sift.last_checkpoint_time(out)
    assert asked[0] <= cut < asked[0] + 0.05 + 1e-4
    assert cut < 0.4
    r = sift.simulate(tiny, out, threads=1, resume=True)
    assert r["resumed_from_s"] == pytest.approx(cut)
    whole = cli_json(exe, "attempts", tiny_run[0], "--json")
    resumed = cli_json(exe, "attempts", out, "--json")
    whole.pop("run_file"), resumed.pop("run_file")
    assert resumed == whole


def test_ctrl_c_in_a_real_process(exe, tiny, tmp_path):
    """SIGINT to a Python process inside simulate: KeyboardInterrupt there, the file resumable."""
    out = tmp_path / "sig.h5"
    script = (
        "import sys, sift\n"
        "def p(x):\n"
        "    if x['time_s'] >= 0.1: print('running', flush=True)\n"
        f"sift.simulate({str(tiny)!r}, {str(out)!r}, threads=1, end_time=20, progress=p)\n"
    )
    # SIGINT back to its default in the child: a shell ignores it in the commands it runs in the background
    # (as a CI job may run this suite), and Python installs its KeyboardInterrupt handler only where SIGINT
    # is not ignored at startup, as it is not for a program run from a terminal.
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=os.environ.copy(),
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.stdout.readline().strip() == "running"
    proc.send_signal(signal.SIGINT)
    out_text, err = proc.communicate(timeout=60)
    assert "KeyboardInterrupt" in err, (proc.returncode, out_text[-200:], err[-500:])
    cut = sift.last_checkpoint_time(out)
    assert 0.1 <= cut < 20
    # the command line resumes what Python left
    run_cli(exe, "simulate", tiny, "-o", out, "--threads", "1", "--resume", "--end-time", f"{cut + 0.05:.6f}",
            "--quiet")
    assert sift.last_checkpoint_time(out) == pytest.approx(cut + 0.05, abs=1e-4)


def test_the_gil_is_released(tiny, tmp_path):
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.002)

    t = threading.Thread(target=tick)
    t.start()
    t0 = time.perf_counter()
    try:
        sift.simulate(tiny, tmp_path / "g.h5", threads=1)
    finally:
        t1 = time.perf_counter()
        done.set()
        t.join()
    during = [x for x in ticks if t0 < x < t1]
    # a thread that held the GIL through the run would leave no tick inside it
    assert len(during) >= 0.25 * (t1 - t0) / 0.002


def test_errors(tiny, tmp_path):
    with pytest.raises(sift.InputError) as e:
        sift.simulate(tiny, tmp_path / "x.h5", threads=2000)
    assert e.value.field == "--threads"
    with pytest.raises(sift.InputError) as e:
        sift.simulate(tiny, tmp_path / "x.h5", end_time=-1)
    assert e.value.field == "--end-time"
    sift.simulate(tiny, tmp_path / "y.h5", threads=1, end_time=0.05)
    other = sift.load_case(tiny)
    other.run.seed = 99
    with pytest.raises(sift.InputError) as e:
        sift.simulate(other, tmp_path / "y.h5", threads=1, resume=True)
    assert e.value.field == "--resume"
