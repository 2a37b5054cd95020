#!/usr/bin/env python3
"""A design sweep with prediction bands: the aperture length along the flow (a_y) of the base deck from 3
to 14 mm, predicted by a fitted model with its 95 % intervals (the delta method of calibration/bands.hpp,
as `sift predict --vary` prints them), and the slot that cuts at a chosen size.

    python3 examples/design_sweep.py [--fit FIT.json] [--case CASE.toml] [--cut-mm 3] [-o OUT_DIR]

Writes sweep.png (d50 and % passing of each class against a_y, with their bands) and sweep.csv (the
prediction as a table) into OUT_DIR.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import sift

root = pathlib.Path(__file__).resolve().parent.parent
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--fit", default=root / "data" / "studies" / "aperture-shape" / "fits" / "shape-lanes.json")
parser.add_argument("--case", default=root / "data" / "cases" / "base.toml")
parser.add_argument("--cut-mm", type=float, default=3.0)
parser.add_argument("-o", "--out", default=".")
args = parser.parse_args()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

fit = sift.load_fit(args.fit)
case = sift.load_case(args.case)
a_y = np.linspace(3.0, 14.0, 45)
p = fit.predict({"aperture_y_mm": a_y}, case=case, bands=True)
table = p.frame()
table.to_csv(out / "sweep.csv", index=False)

fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 6.5), sharex=True)
top.fill_between(a_y, p.d50_mm_ci_low, p.d50_mm_ci_high, alpha=0.3, label="95 % interval")
top.plot(a_y, p.d50_mm, label="d50")
top.axhline(args.cut_mm, color="k", lw=0.8, ls="--")
top.set(ylabel="d50 (mm)", title=f"{fit.model} on {case.deck.name}: sweep of a_y")
top.legend(fontsize=8)
for k, d in enumerate(p.diameter_mm):
    line, = bottom.plot(a_y, p.percent_passing[:, k], label=f"{d:g} mm")
    bottom.fill_between(a_y, p.percent_passing_ci_low[:, k], p.percent_passing_ci_high[:, k],
                        color=line.get_color(), alpha=0.2)
bottom.set(xlabel="a_y (mm)", ylabel="% passing")
bottom.legend(fontsize=7, ncol=2)
for ax in (top, bottom):
    ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(out / "sweep.png", dpi=110)

# The slot whose d50 is the cut: the sweep is fine enough to interpolate where d50 rises through it.
ok = np.isfinite(p.d50_mm)
if np.any(p.d50_mm[ok] >= args.cut_mm) and np.any(p.d50_mm[ok] <= args.cut_mm):
    at = np.interp(args.cut_mm, p.d50_mm[ok], a_y[ok])
    lo = np.interp(args.cut_mm, p.d50_mm_ci_high[ok], a_y[ok])
    hi = np.interp(args.cut_mm, p.d50_mm_ci_low[ok], a_y[ok])
    print(f"d50 = {args.cut_mm:g} mm at a_y = {at:.2f} mm (band of d50 crosses it between {lo:.2f} and {hi:.2f} mm)")
else:
    print(f"d50 = {args.cut_mm:g} mm is outside the sweep")
print(f"wrote {out / 'sweep.png'} and {out / 'sweep.csv'} ({len(table)} designs)")
