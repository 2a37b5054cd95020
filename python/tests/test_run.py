"""Run files: the per-class summary is `sift attempts --json`'s, and the event tables agree with it."""

import numpy as np
import pandas as pd
import pytest

import sift
from conftest import cli_json, run_cli


def test_summary_is_the_commands(exe, tiny_run):
    run_file, _ = tiny_run
    run = sift.read_run(run_file)
    assert run.json == cli_json(exe, "attempts", run_file, "--json")
    later = sift.read_run(run_file, steady_from=0.2)
    assert later.json == cli_json(exe, "attempts", run_file, "--json", "--steady-from", "0.2")
    assert later.json["classes"] != run.json["classes"]  # the window matters


def test_class_table(tiny_run):
    run = sift.read_run(tiny_run[0])
    table = run.classes
    assert isinstance(table, pd.DataFrame)
    assert list(table["diameter_mm"]) == [2.0, 3.0, 4.0]
    for row, doc in zip(table.itertuples(), run.json["classes"]):
        assert row.percent_passing == doc["percent_passing"]
        assert row.passed_count == doc["passed_count"]
    a = run.class_array()
    assert a.dtype.names[0] == "diameter_mm"
    assert np.array_equal(a["fed_count"], table["fed_count"].to_numpy())


def test_event_tables_agree_with_the_summary(tiny_run):
    run = sift.read_run(tiny_run[0])
    out = run.events("outflow")
    feed = run.events("feed")
    attempts = run.events("attempts")
    assert out.dtype["particle"] == np.uint64 and attempts.dtype["outcome"] == np.uint8
    summary = run.json["run_summary"]
    for k, s in enumerate(summary):
        assert np.count_nonzero((out["size_class"] == k) & (out["kind"] == 0)) == s["undersize_count"]
        assert np.count_nonzero((out["size_class"] == k) & (out["kind"] == 1)) == s["oversize_count"]
        assert np.count_nonzero(feed["size_class"] == k) == s["fed_count"]
    # every undersize particle's last attempt passed
    passes = attempts[attempts["outcome"] == 1]
    assert set(passes["particle"]) == set(out[out["kind"] == 0]["particle"])
    frame = run.attempts
    assert isinstance(frame, pd.DataFrame) and len(frame) == len(attempts)
    assert set(frame["outcome"].cat.categories) == {"failure", "pass", "open"}
    assert (run.outflow["kind"] == "undersize").sum() == sum(s["undersize_count"] for s in summary)
    # every attempt is a landing or a crossing, and the summary's counts by kind are the table's
    assert set(frame["kind"].unique()) <= {"landing", "crossing"}
    steady = run.json["steady_from_s"]
    closed = attempts[(attempts["outcome"] != 2) & (attempts["time_s"] >= steady)]
    for k, c in enumerate(run.json["classes"]):
        mine = closed[closed["size_class"] == k]
        assert c["landings"] == np.count_nonzero(mine["kind"] == 0)
        assert c["crossings"] == np.count_nonzero(mine["kind"] == 1)
        assert c["landings"] + c["crossings"] == c["attempts"]


def test_errors(tmp_path):
    not_a_run = tmp_path / "x.h5"
    not_a_run.write_text("no")
    with pytest.raises(sift.InputError) as e:
        sift.read_run(not_a_run)
    assert str(not_a_run) in str(e.value)
    with pytest.raises(sift.InputError):
        sift.read_run(tmp_path / "missing.h5")


def test_without_pandas(monkeypatch, tiny_run):
    """numpy alone: the tables are structured arrays."""
    monkeypatch.setattr(sift, "_pandas", lambda: None)
    run = sift.read_run(tiny_run[0])
    assert isinstance(run.classes, np.ndarray) and run.classes.dtype.names[0] == "diameter_mm"
    assert isinstance(run.attempts, np.ndarray) and "outcome" in run.attempts.dtype.names
    with pytest.raises(sift.RuntimeFailure):
        run.frame("attempts")


def test_a_study_summary_reads_as_its_run(exe, tiny_run, tmp_path):
    summary = tmp_path / "tiny.json"
    summary.write_text(run_cli(exe, "attempts", tiny_run[0], "--json")[1])
    run = sift.read_run(summary)
    assert run.json == sift.read_run(tiny_run[0]).json
    with pytest.raises(sift.InputError):
        run.events("attempts")


def test_snapshots_are_lazy_and_match_the_run(tiny_run):
    run = sift.read_run(tiny_run[0])
    snaps = run.snapshots
    assert isinstance(snaps, sift.Snapshots) and len(snaps) >= 2
    assert np.all(np.diff(snaps.times) > 0) and snaps.counts.dtype == np.int64
    last = snaps[-1]
    # the last frame is written at the end of the run: the spheres the summary counts as on the deck
    assert len(last["diameter"]) == sum(s["on_deck_count"] for s in run.json["run_summary"])
    assert last["position"].shape == (len(last["diameter"]), 3) and last["time_s"] == snaps.times[-1]
    diameters = np.array([c["diameter_mm"] for c in run.json["classes"]]) * 1e-3
    for frame in snaps:  # one frame at a time, each the size its index says
        assert len(frame["id"]) == snaps.counts[list(snaps.times).index(frame["time_s"])]
        assert np.allclose(frame["diameter"], diameters[frame["size_class"]])
    assert snaps.at(snaps.times[1] + 1e-9)["step"] == snaps.steps[1]
    with pytest.raises(IndexError):
        snaps[len(snaps)]


def test_bed_is_the_commands_and_consistent(tiny_run):
    run = sift.read_run(tiny_run[0])
    bed = run.bed
    assert isinstance(bed, pd.DataFrame) and len(bed) == run.json["segments"]
    b = run.json["bed"]
    assert b["frames"] > 0
    # speed = flow / holdup per metre, as the document defines them (docs/physics.md, "Bed quantities")
    seg_m = run.case.deck.length_mm * 1e-3 / run.json["segments"]
    width_m = run.case.deck.width_mm * 1e-3
    for flow, holdup, v in zip(b["mass_flow_kg_s"], b["holdup_kg_m2"], b["transport_speed_m_s"]):
        if holdup and v is not None:
            assert v == pytest.approx(flow / (holdup * width_m), rel=1e-9)
    assert len(run.json["classes"][0]["attempts_per_m_by_segment"]) == run.json["segments"]


def test_p_along_the_deck_is_the_attempt_tables(tiny_run):
    # p_per_attempt_by_segment: passes over closed attempts begun in each segment in the steady window
    # (docs/physics.md, "Bed quantities"), recounted here from the run's own attempt table.
    run = sift.read_run(tiny_run[0])
    j = run.json
    n_seg = j["segments"]
    seg_m = run.case.deck.length_mm * 1e-3 / n_seg
    a = run.attempts
    a = a[(a.time_s >= j["steady_from_s"]) & (a.time_s <= j["end_time_s"]) & (a.outcome != "open")]
    seg = (a.y // seg_m).clip(0, n_seg - 1).astype(int)
    checked = 0
    for c, cls in enumerate(j["classes"]):
        for k in range(n_seg):
            m = (a.size_class == c) & (seg == k)
            closed = int(m.sum())
            assert cls["closed_attempts_by_segment"][k] == closed
            p = cls["p_per_attempt_by_segment"][k]
            if closed == 0:
                assert p is None
            else:
                assert p == pytest.approx(float((a.outcome[m] == "pass").sum()) / closed, rel=1e-12)
                checked += 1
    assert checked > 0


def test_a_summary_has_no_snapshots(summaries):
    run = sift.read_run(summaries[0])
    with pytest.raises(sift.InputError):
        run.snapshots
