#!/usr/bin/env python3
"""The multi-fidelity test of the aperture-shape study (docs/study-aperture-shape.md, "Probe and DEM
together"): DEM at three designs (square, ay7, ax7), the probe at all seven; predict the other four and
compare with their DEM runs, beside DEM-only models fitted to the same three runs.

usage: scripts/multifidelity_study.py STUDY_DIR PROBE_DIR OUT_DIR [SIFT]
STUDY_DIR holds runs/*.h5 and summaries/*.json (a `sift study` output); PROBE_DIR the `sift passage
--json` results named after the case files (base.json, series_ay7.json, ...)."""
import json
import math
import pathlib
import subprocess
import sys

study, probe_dir, out = (pathlib.Path(a) for a in sys.argv[1:4])
sift = sys.argv[4] if len(sys.argv) > 4 else "build/apps/sift/sift"
out.mkdir(parents=True, exist_ok=True)
cases = pathlib.Path("data/cases")
trained = ["base", "series_ay7", "series_ax7"]
held_out = ["series_ay14", "series_ax14", "series_ay10p5", "series_ax10p5"]
runs = [str(study / "runs" / f"{c}-seed1.h5") for c in trained]
probes = [str(probe_dir / f"{c}.json") for c in trained + held_out]

fits = {
    # name: (model, inputs, extra flags)
    "bed-shape-constant (DEM passings + DEM p + probe at 7)": ("bed-shape-constant", runs + probes, ["--p-attempt"]),
    "shape-constant (DEM passings)": ("shape-constant", runs, []),
    "exponent-constant (DEM passings)": ("exponent-constant", runs, []),
}


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r.stdout


def truth(case):
    s = json.loads((study / "summaries" / f"{case}-seed1.json").read_text())
    classes = s["attempts"]["classes"] if "attempts" in s else s["classes"]
    return {round(c["diameter_mm"], 3): c for c in classes}


rows = []
for label, (model, inputs, flags) in fits.items():
    slug = model
    fit_file = out / f"fit-{slug}.json"
    run([sift, "fit", *inputs, "--model", model, "--no-leave-one-out", "-o", str(fit_file), *flags])
    errors = []
    for case in held_out:
        pred = json.loads(run([sift, "predict", str(fit_file), str(cases / f"{case}.toml"), "--json"]))
        (out / f"pred-{slug}-{case}.json").write_text(json.dumps(pred, indent=1))
        t = truth(case)
        cells = []
        for c in pred["classes"]:
            d = round(c["diameter_mm"], 3)
            if d not in t or d >= 3.5:
                continue
            dem = t[d]["percent_passing"]
            p, lo, hi = c["percent_passing"], c.get("percent_passing_ci_low"), c.get("percent_passing_ci_high")
            errors.append(p - dem)
            inside = lo is not None and lo <= dem <= hi
            if d >= 2.5:
                cells.append(f"{d:g}: {p:.1f} [{lo:.1f}, {hi:.1f}] vs {dem:.1f}{'' if inside else ' (outside)'}")
        rows.append((label, case, "; ".join(cells)))
    rmse = math.sqrt(sum(e * e for e in errors) / len(errors))
    worst = max(errors, key=abs)
    rows.append((label, "all four", f"RMSE {rmse:.2f} pp, worst {worst:+.1f} pp over {len(errors)} class points"))

print("| fit (DEM at base, ay7, ax7) | held-out design | % passing 2.5 / 3.0 / 3.25 mm: predicted [95 %] vs DEM |")
print("|---|---|---|")
for label, case, text in rows:
    print(f"| {label} | {case} | {text} |")
