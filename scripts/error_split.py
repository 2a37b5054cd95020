#!/usr/bin/env python3
"""Splits a fit's error on each passable class point into its attempts' and its p per attempt's parts
(docs/study-operating-space.md, "Is the gap the model's or the designs'?"): for every summary, the fit
predicts the case the summary carries (`sift predict FIT CASE --json`), and each class observed between
0.5 and 99.5 % passing gets ln(model's attempts per metre / DEM's) and ln(model's p per attempt / DEM's).
A Whiten & White model's passing depends on the product of the two (cll P = ln n + ln(-ln(1 - p))), so
errors of opposite sign that cancel in the passing say the passings alone cannot tell the two apart.

Prints per point, then per diameter over the summaries and the correlation of the two parts, as text.
Usage: scripts/error_split.py [--sift BIN] FIT.json SUMMARY.json...
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import tempfile


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sift", default="build/apps/sift/sift")
    ap.add_argument("fit")
    ap.add_argument("summaries", nargs="+")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for path in a.summaries:
            s = json.load(open(path))
            case = os.path.join(work, "case.toml")
            open(case, "w").write(s["case_toml"])
            out = subprocess.run([a.sift, "predict", a.fit, case, "--json"], check=True, capture_output=True, text=True)
            pred = {round(c["diameter_mm"], 6): c for c in json.loads(out.stdout)["classes"]}
            for c in s["classes"]:
                if not 0.5 <= c["percent_passing"] <= 99.5:
                    continue
                m = pred[round(c["diameter_mm"], 6)]
                if min(c["attempts_per_m"], c["p_per_attempt"], m["attempts_per_m"], m["p_per_attempt"]) <= 0:
                    continue
                rows.append((s["design"], c["diameter_mm"], c["percent_passing"], m["percent_passing"],
                             math.log(m["attempts_per_m"] / c["attempts_per_m"]),
                             math.log(m["p_per_attempt"] / c["p_per_attempt"])))
    print("design        d (mm)  DEM %   model %   ln(attempts ratio)  ln(p ratio)")
    for r in rows:
        print(f"{r[0]:12s}  {r[1]:5.2f}  {r[2]:6.1f}  {r[3]:7.1f}   {r[4]:+8.2f}           {r[5]:+6.2f}")
    print("\nper diameter: points, mean ln(attempts ratio), mean ln(p ratio)")
    for d in sorted({r[1] for r in rows}):
        sub = [r for r in rows if r[1] == d]
        print(f"  {d:5.2f} mm  {len(sub):3d}  {statistics.mean(r[4] for r in sub):+.2f}  {statistics.mean(r[5] for r in sub):+.2f}")
    da, dp = [r[4] for r in rows], [r[5] for r in rows]
    rms = lambda x: math.sqrt(sum(v * v for v in x) / len(x))
    print(f"\n{len(rows)} points: rms ln(attempts ratio) {rms(da):.2f}, rms ln(p ratio) {rms(dp):.2f}, "
          f"their correlation {statistics.correlation(da, dp):+.2f}")


if __name__ == "__main__":
    main()
