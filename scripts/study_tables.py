#!/usr/bin/env python3
"""Markdown tables of a `sift study` output folder (summaries/, fits/summary.json, study.json), for the
study documents in docs/. Usage: scripts/study_tables.py DIR"""
import json
import math
import pathlib
import sys

root = pathlib.Path(sys.argv[1])
study = json.loads((root / "study.json").read_text())
runs = {r["name"]: r for r in study["runs"]}
summaries = {p.stem: json.loads(p.read_text()) for p in sorted((root / "summaries").glob("*.json"))}


def f(x, spec="{:.2f}"):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else spec.format(x)


def design(s):
    import tomllib
    deck = tomllib.loads(s["case_toml"])["deck"]
    return deck


print("## Runs\n")
print("| run | a_x × a_y (mm) | b_x × b_y (mm) | width (mm) | window (s) | outflow/feed | fewest leaving (class) | mass balance (kg) | wall (s) |")
print("|---|---|---|---|---|---|---|---|---|")
for name, s in summaries.items():
    d = design(s)
    w = s["steady_window"]
    r = runs.get(name, {})
    print(f"| {name} | {d['aperture_x_mm']} × {d['aperture_y_mm']} | {d['bar_x_mm']} × {d['bar_y_mm']} | {d['width_mm']} | "
          f"{s['steady_from_s']:.1f}–{s['end_time_s']:.1f} | {w['outflow_to_feed']:.3f} | "
          f"{f(w['min_leaving_passable'], '{:.0f}')} ({w['min_leaving_diameter_mm']} mm) | {s['mass_balance_error_kg']:.1e} | {f(r.get('wall_s'), '{:.0f}')} |")

names = list(summaries)
diam = [c["diameter_mm"] for c in summaries[names[0]]["classes"]]
print("\n## % passing per size class (95 % interval)\n")
print("| d (mm) | " + " | ".join(names) + " |")
print("|---" * (len(names) + 1) + "|")
for k, d in enumerate(diam):
    row = []
    for n in names:
        c = summaries[n]["classes"][k]
        row.append(f"{c['percent_passing']:.1f} [{c['percent_passing_ci_low']:.1f}, {c['percent_passing_ci_high']:.1f}]")
    print(f"| {d} | " + " | ".join(row) + " |")

print("\n## p per attempt (95 % interval, clustered) and the geometric law\n")
print("| d (mm) | " + " | ".join(f"{n} p | {n} geom" for n in names) + " |")
print("|---" * (2 * len(names) + 1) + "|")
for k, d in enumerate(diam):
    row = []
    for n in names:
        c = summaries[n]["classes"][k]
        deck = design(summaries[n])
        ax, ay, bx, by = deck["aperture_x_mm"], deck["aperture_y_mm"], deck["bar_x_mm"], deck["bar_y_mm"]
        g = (ax - d) * (ay - d) / ((ax + bx) * (ay + by)) if d < min(ax, ay) else 0.0
        p = c["p_per_attempt"]
        row.append(f"{f(p, '{:.3f}')} [{f(c['p_per_attempt_ci_low'], '{:.3f}')}, {f(c['p_per_attempt_ci_high'], '{:.3f}')}]")
        row.append(f"{g:.3f}")
    print(f"| {d} | " + " | ".join(row) + " |")

print("\n## Attempts per metre and hazard\n")
print("| d (mm) | " + " | ".join(f"{n} att/m | {n} h(1) / h(5) / h(20) | {n} const-hazard p" for n in names) + " |")
print("|---" * (3 * len(names) + 1) + "|")
for k, d in enumerate(diam):
    row = []
    for n in names:
        c = summaries[n]["classes"][k]
        hz = {h["attempt"]: h["hazard"] for h in c["hazard"]}
        row.append(f(c["attempts_per_m"], "{:.1f}"))
        row.append(" / ".join(f(hz.get(a), "{:.3f}") for a in (1, 5, 20)))
        row.append(f(c["constant_hazard_p_value"], "{:.1e}"))
    print(f"| {d} | " + " | ".join(row) + " |")

print("\n## Along the deck: passed share per 60 mm segment, classes 2.5–3.25 mm\n")
for n in names:
    for c in summaries[n]["classes"]:
        if c["diameter_mm"] in (2.5, 3.0, 3.25):
            print(f"- {n}, {c['diameter_mm']} mm: " + " ".join(f"{x:.3f}" for x in c["along_deck_fraction"]))

fits = root / "fits" / "summary.json"
if fits.exists():
    fs = json.loads(fits.read_text())
    print("\n## Models\n")
    print("| model | k | AIC | R² | RMSE (pp) | leave-one-design-out RMSE (pp) | worst LOO error (pp) |")
    print("|---|---|---|---|---|---|---|")
    for m in sorted(fs["models"], key=lambda m: m.get("aic") if m.get("aic") is not None else 1e9):
        if "error" in m:
            print(f"| {m['model']} | – | {m['error']} | | | | |")
            continue
        print(f"| {m['model']} | {m['parameters']} | {f(m['aic'], '{:.1f}')} | {f(m['r2'], '{:.4f}')} | {f(m['rmse_percentage_points'])} | "
              f"{f(m['leave_one_out_rmse_percentage_points'])} | {f(m['leave_one_out_max_error_percentage_points'])} |")
    print(f"\nbest by AIC: {fs['best_by_aic']}; best by leave-one-design-out: {fs['best_by_leave_one_out']}")
