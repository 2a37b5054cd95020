#!/usr/bin/env python3
"""Held-out coverage of the total prediction band (parameter + model discrepancy) on the project's DEM designs.

docs/models.md, "Model discrepancy": every design is held out in turn, the model is refitted without it by
`sift fit` (which learns the discrepancy from its own leave-one-design-out folds of the remaining designs),
the held-out design is predicted by `sift predict --json` from its case (the summary's case_toml), and its
DEM passing per class is compared with the parameter band (percent_passing_ci_*) and the total band
(percent_passing_total_*).

Class points counted: passable (d below the smaller aperture side, d_over_a < 1) and not trivially whole
(DEM passing below 99 %: a class at 99.9 % is inside any band that reaches 100 %). The all-passable count is
reported beside it.

Three sets:
  all     the seven seed-1 designs of the aperture-shape study and the exploration's designs, each held out
          from the other nine;
  study   the seven study designs, each held out from the other six;
  explore the exploration's designs predicted from the fit to the seven study designs (the case that
          motivated issue 23: a 7 x 7 mm deck outside the study's shapes).

Usage: scripts/discrepancy_coverage.py [--sift build/apps/sift/sift] [--models a,b,c] [--json OUT]
Run from the repository root; writes temporary files only under a temporary folder.
"""

import argparse
import glob
import json
import math
import os
import subprocess
import sys
import tempfile

STUDY = "data/studies/aperture-shape/summaries/*-seed1.json"
EXPLORE = "data/explore/aperture-shape/summaries/*.json"
MODELS = "shape-lanes,shape-constant,shape-landing-lanes,shape-lanes-frailty,shape-depth,exponent-constant"


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), r.stderr))
    return r.stdout


def held_out(sift, model, train, test, tmp):
    """Fit `model` to the summaries `train`, predict the summary `test`; per class records."""
    fit = os.path.join(tmp, "fit.json")
    run([sift, "fit", *train, "--model", model, "-o", fit])
    with open(test) as f:
        summary = json.load(f)
    case = os.path.join(tmp, "case.toml")
    with open(case, "w") as f:
        f.write(summary["case_toml"])
    pred = json.loads(run([sift, "predict", fit, case, "--json"]))
    observed = {round(c["diameter_mm"], 6): c["percent_passing"] for c in summary["classes"]}
    out = []
    for c in pred["classes"]:
        obs = observed.get(round(c["diameter_mm"], 6))
        if obs is None or not (c.get("d_over_a", 2) < 1):
            continue
        out.append(
            {
                "design": summary["design"],
                "diameter_mm": c["diameter_mm"],
                "observed": obs,
                "predicted": c["percent_passing"],
                "ci": (c.get("percent_passing_ci_low"), c.get("percent_passing_ci_high")),
                "total": (c.get("percent_passing_total_low"), c.get("percent_passing_total_high")),
                "distance_spans": (pred.get("discrepancy") or {}).get("distance_spans"),
            }
        )
    return out


def inside(band, x):
    lo, hi = band
    return lo is not None and hi is not None and lo <= x <= hi


def tally(points):
    pts = [p for p in points if p["observed"] < 99.0]
    n = len(pts)

    def frac(key):
        return sum(inside(p[key], p["observed"]) for p in pts) / n if n else math.nan

    def width(key):
        w = [p[key][1] - p[key][0] for p in pts if p[key][0] is not None and p[key][1] is not None]
        return sum(w) / len(w) if w else math.nan

    every = [p for p in points]
    return {
        "points": n,
        "parameter_coverage": frac("ci"),
        "total_coverage": frac("total"),
        "parameter_width_pp": width("ci"),
        "total_width_pp": width("total"),
        "all_passable_points": len(every),
        "all_passable_total_coverage": (
            sum(inside(p["total"], p["observed"]) for p in every) / len(every) if every else math.nan
        ),
        "misses": [
            "%s %.3g mm: DEM %.1f, total [%.1f, %.1f]"
            % (p["design"], p["diameter_mm"], p["observed"], p["total"][0] or math.nan, p["total"][1] or math.nan)
            for p in pts
            if not inside(p["total"], p["observed"])
        ],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sift", default="build/apps/sift/sift")
    ap.add_argument("--models", default=MODELS)
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    study = sorted(glob.glob(STUDY))
    explore = sorted(glob.glob(EXPLORE))
    if len(study) < 3:
        sys.exit("no study summaries under " + STUDY + " (run from the repository root)")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for model in a.models.split(","):
            sets = {"all": [], "study": [], "explore": []}
            everything = study + explore
            for s in everything:
                sets["all"] += held_out(a.sift, model, [x for x in everything if x != s], s, tmp)
            for s in study:
                sets["study"] += held_out(a.sift, model, [x for x in study if x != s], s, tmp)
            for s in explore:
                sets["explore"] += held_out(a.sift, model, study, s, tmp)
            results[model] = {k: tally(v) for k, v in sets.items()}
    print("| model | set | class points | parameter band covers | total band covers | mean width parameter / total (pp) | all passable: total covers |")
    print("|---|---|---|---|---|---|---|")
    for model, r in results.items():
        for k in ("all", "study", "explore"):
            t = r[k]
            print(
                "| `%s` | %s | %d | %.0f %% | %.0f %% | %.1f / %.1f | %.0f %% of %d |"
                % (
                    model,
                    k,
                    t["points"],
                    100 * t["parameter_coverage"],
                    100 * t["total_coverage"],
                    t["parameter_width_pp"],
                    t["total_width_pp"],
                    100 * t["all_passable_total_coverage"],
                    t["all_passable_points"],
                )
            )
    for model, r in results.items():
        for k in ("all", "study", "explore"):
            if r[k]["misses"]:
                print("%s, %s: outside the total band: %s" % (model, k, "; ".join(r[k]["misses"])))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
