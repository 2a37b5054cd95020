#!/usr/bin/env python3
"""A study's analysis in Python: the committed aperture-shape study's summaries (one per DEM run) read
with sift.read_run, its best model by leave-one-design-out drawn against them.

    python3 examples/study_analysis.py [STUDY_DIR] [-o OUT_DIR]

Writes three figures into OUT_DIR (default .): passing.png (% passing against d, with the 95 % intervals
of each run), p_attempt.png (p per attempt against d / a, a the smaller side of the aperture: where the
single-attempt probability of a slot and of a square meet or part), partition.png (the partition to
oversize of each design, the DEM's as points and the model's prediction as lines). Prints a table of
the designs.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files, not windows: this runs in tests and on machines without a display
import matplotlib.pyplot as plt
import numpy as np

import sift

here = pathlib.Path(__file__).resolve().parent
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("study", nargs="?", default=here.parent / "data" / "studies" / "aperture-shape")
parser.add_argument("-o", "--out", default=".")
args = parser.parse_args()
study = pathlib.Path(args.study)
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# First seeds: one run per design (the study's fits use the same ones).
runs = [sift.read_run(p) for p in sorted((study / "summaries").glob("*-seed1.json"))]
best = (study / "fits" / "summary.json")
import json  # noqa: E402  (only for the study's own summary of its fits)

best_model = json.loads(best.read_text())["best_by_leave_one_out"]
fit = sift.load_fit(study / "fits" / f"{best_model}.json")



def bars(value, low, high):
    """Error-bar lengths of an interval; clipped at 0, since an interval at 0 % or 100 % (or one on
    the logit scale) may end a rounding error inside its own point, and matplotlib refuses a negative."""
    value, low, high = (np.asarray(x, dtype=float) for x in (value, low, high))
    return np.clip([value - low, high - value], 0, None)


print(f"{'design':>10} {'a_x mm':>7} {'a_y mm':>7} {'d50 DEM':>11} {'d50 model':>10}")
fig1, ax1 = plt.subplots(figsize=(6, 4))
fig2, ax2 = plt.subplots(figsize=(6, 4))
fig3, ax3 = plt.subplots(figsize=(6, 4))
for run in runs:
    c = run.classes  # a DataFrame: one row per size class
    case = run.case  # the case the run was made with, from its echo
    ax, ay = case.deck.aperture_x_mm, case.deck.aperture_y_mm
    d = c["diameter_mm"].to_numpy()
    line = ax1.errorbar(d, c["percent_passing"],
                        yerr=bars(c["percent_passing"], c["percent_passing_ci_low"], c["percent_passing_ci_high"]),
                        marker="o", ms=3, capsize=2, label=run.design)
    colour = line[0].get_color()
    p = c["p_per_attempt"].to_numpy()
    ok = np.isfinite(p)
    ax2.errorbar(d[ok] / min(ax, ay), p[ok],
                 yerr=bars(p[ok], c["p_per_attempt_ci_low"].to_numpy()[ok], c["p_per_attempt_ci_high"].to_numpy()[ok]),
                 marker="o", ms=3, capsize=2, color=colour, label=run.design)
    partition = 1 - c["percent_passing"].to_numpy() / 100
    ax3.plot(d, partition, "o", color=colour, ms=4)
    pred = fit.predict(case=case)
    ax3.plot(pred.diameter_mm, 1 - pred.percent_passing[0] / 100, "-", color=colour, label=run.design)
    # the DEM's cut: where its partition crosses 1/2 (linear between classes)
    dem_d50 = np.interp(0.5, partition, d) if np.all(np.diff(partition) >= 0) else float("nan")
    print(f"{run.design:>10} {ax:7.2f} {ay:7.2f} {dem_d50:11.3f} {pred.d50_mm[0]:10.3f}")

ax1.set(xlabel="d (mm)", ylabel="% passing", title="DEM passing per class (95 % intervals)")
ax2.set(xlabel="d / a  (a: smaller side of the aperture)", ylabel="p per attempt", yscale="log",
        title="Single-attempt probability")
ax3.set(xlabel="d (mm)", ylabel="partition to oversize", title=f"Partition curves: DEM (points), {best_model}")
for fig, ax, name in [(fig1, ax1, "passing"), (fig2, ax2, "p_attempt"), (fig3, ax3, "partition")]:
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=110)
    print(f"wrote {out / (name + '.png')}")
