#!/usr/bin/env python3
"""Predictions made before the DEM ran, against what it then gave (docs/study-operating-space.md, "The
second batch"): for each prediction PRED_DIR/NAME.json (`sift predict FIT CASE --json`, written before the
run) and the run's summary (SUMMARY_DIR/NAME-seed*.json), the error of % passing per class, the passable
points (observed between 0.5 and 99.5 %) within 3 points, and how often the prediction's two bands hold
the DEM's value on the passable points: the parameter band (percent_passing_ci_low/high) and the total
band with the model's discrepancy (percent_passing_total_low/high). A band that covers far less often
than its level on designs the fit never saw is too narrow there.

Usage: scripts/prospective_check.py PRED_DIR SUMMARY_DIR [--json]
"""
import argparse
import glob
import json
import math
import os


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("predictions")
    ap.add_argument("summaries")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    per_design, allsq, pas = [], [], []
    cover = {"parameter": 0, "total": 0}
    for path in sorted(glob.glob(os.path.join(a.summaries, "*.json"))):
        s = json.load(open(path))
        pred_path = os.path.join(a.predictions, s["design"] + ".json")
        if not os.path.exists(pred_path):
            continue
        pred = {round(c["diameter_mm"], 6): c for c in json.load(open(pred_path))["classes"]}
        errs = []
        for c in s["classes"]:
            m = pred[round(c["diameter_mm"], 6)]
            o = c["percent_passing"]
            e = m["percent_passing"] - o
            allsq.append(e * e)
            if 0.5 <= o <= 99.5:
                errs.append((c["diameter_mm"], o, m["percent_passing"], e))
                pas.append(e)
                cover["parameter"] += m["percent_passing_ci_low"] <= o <= m["percent_passing_ci_high"]
                cover["total"] += m["percent_passing_total_low"] <= o <= m["percent_passing_total_high"]
        per_design.append({"design": s["design"], "passable": errs,
                           "rmse_passable_pp": math.sqrt(sum(e[3] ** 2 for e in errs) / len(errs)) if errs else math.nan})
    n = len(pas)
    out = {"designs": len(per_design), "class_points": len(allsq),
           "rmse_pp": math.sqrt(sum(allsq) / len(allsq)) if allsq else math.nan,
           "passable_points": n, "rmse_passable_pp": math.sqrt(sum(e * e for e in pas) / n) if n else math.nan,
           "within_3pp": sum(abs(e) <= 3 for e in pas), "parameter_band_covers": cover["parameter"],
           "total_band_covers": cover["total"], "per_design": per_design}
    if a.json:
        print(json.dumps(out, indent=2))
        return
    print("| design | passable classes: DEM % / predicted % | RMSE, passable (pp) |")
    print("|---|---|---|")
    for d in per_design:
        cells = ", ".join(f"{e[0]:g} mm {e[1]:.1f} / {e[2]:.1f}" for e in d["passable"])
        print(f"| {d['design']} | {cells} | {d['rmse_passable_pp']:.2f} |")
    print(f"\n{out['designs']} designs: RMSE {out['rmse_pp']:.2f} pp over {out['class_points']} class points, "
          f"{out['rmse_passable_pp']:.2f} over the {n} passable; {out['within_3pp']} of {n} within 3 pp; "
          f"the parameter band holds the DEM's value on {out['parameter_band_covers']} of {n}, "
          f"the total band on {out['total_band_covers']} of {n}.")


if __name__ == "__main__":
    main()
