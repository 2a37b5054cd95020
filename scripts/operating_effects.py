#!/usr/bin/env python3
"""Each operating variable's effect on the screen, from the operating-space study's DEM runs, as a
screening engineer reads it (docs/study-operating-space.md, "What each variable does").

Usage: scripts/operating_effects.py data/studies/operating-space/summaries/*.json   (prints Markdown)
       scripts/operating_effects.py --model FIT.json [--sift BIN] SUMMARY...

Per run, from its summary: the cut size d50 and the ecart probable Ep of the partition curve (oversize
E(d) = 1 - fraction passing, interpolated in ln d between classes as process_models/partition.hpp does),
both also over the deck's smaller aperture a; and the mechanisms: the bed's speed v and mean holdup L
(docs/physics.md, "Bed quantities"), the finest class's attempts per metre and the p per attempt of the
class nearest d/a = 0.86 (3 mm on a 3.5 mm aperture, 4.75 mm on 5.5 mm: interpolated in ln p against
d/a between the two classes around it).

Effects: a least-squares fit of each quantity (or its logarithm, for the positive ones that span a
factor) on the five operating variables, each scaled to [0, 1] over the study's range, plus one intercept
per deck (the design is a Latin hypercube across the decks, so the variables are near-orthogonal). A
coefficient is the change across the variable's whole range, the others held; its 95 % interval is
t(0.975, dof) times the ordinary least-squares standard error with the residual variance of the fit
(dof = runs - 9: 8 for the first batch's 17 runs, 16 with the second batch's 8). It is a first-order (linear) screening of effects, not a response surface: a
variable whose effect is not monotone over its range would show a small coefficient.

`--coverage N` also checks the intervals' coverage on N synthetic data sets drawn from each fitted linear
model with normal errors of its residual sd (the runs' own design matrix): the share of intervals that
cover the coefficient the data were drawn with, which should be 95 %. It tests the interval's arithmetic
and its t quantile on this design, not the linearity it assumes.

`--model FIT.json` compares the model's effects with the DEM's: each run's case (the summary's
case_toml) predicted by `sift predict FIT CASE --json` (BIN: build/apps/sift/sift), the same quantities
taken from the prediction (its % passing per class, attempts per metre and p per attempt), the same
regression; per variable and quantity, the DEM's effect with its interval, the model's, and whether the
model's lies inside the DEM's interval. The model's effect has no sampling error of its own (a prediction
is exact); its regression residual is the model's departure from a linear response.
"""
import json
import math
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np

# The study's ranges (scripts/operating_design.py): each variable scaled to [0, 1].
RANGES = {
    "feed per metre (× 2.31 kg/s/m)": (0.5, 3.0),
    "normal throw number Γ_n": (1.1, 4.0),
    "frequency f (Hz)": (15.0, 30.0),
    "stroke angle β (°)": (30.0, 60.0),
    "incline α (°)": (5.0, 25.0),
}
def t975(dof):
    """The 0.975 quantile of Student's t with `dof` degrees of freedom: bisection on its CDF, the density
    integrated by Simpson's rule (to 1e-6; t975(8) = 2.306, t975(16) = 2.120)."""
    c = math.gamma((dof + 1) / 2) / (math.sqrt(dof * math.pi) * math.gamma(dof / 2))

    def upper_half(x, n=400):  # P(0 < T < x)
        h = x / n
        f = [c * (1 + (i * h) ** 2 / dof) ** (-(dof + 1) / 2) for i in range(n + 1)]
        return h / 3 * (f[0] + f[-1] + 4 * sum(f[1:-1:2]) + 2 * sum(f[2:-1:2]))

    lo, hi = 0.0, 50.0
    while hi - lo > 1e-7:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if upper_half(mid) < 0.475 else (lo, mid)
    return (lo + hi) / 2


def partition_size(d, e, level):
    for k in range(len(d) - 1):
        if (e[k] - level) * (e[k + 1] - level) <= 0 and e[k] != e[k + 1]:
            t = (level - e[k]) / (e[k + 1] - e[k])
            return math.exp(math.log(d[k]) + t * (math.log(d[k + 1]) - math.log(d[k])))
    return float("nan")


def predicted(summary, fit, sift):
    """The summary with its classes' passings and attempt statistics replaced by the model's."""
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "case.toml"
        case.write_text(summary["case_toml"], encoding="utf-8")
        out = subprocess.run([sift, "predict", fit, str(case), "--json"], check=True, capture_output=True, text=True)
    p = json.loads(out.stdout)
    classes = []
    for c, m in zip(summary["classes"], p["classes"]):
        c = dict(c)
        c["percent_passing"] = m["percent_passing"]
        c["attempts_per_m"] = m.get("attempts_per_m") or float("nan")
        c["p_per_attempt"] = m.get("p_per_attempt") or 0.0
        classes.append(c)
    return {**summary, "classes": classes}


def run(path, fit=None, sift=None):
    s = json.load(open(path, encoding="utf-8"))
    if fit:
        s = predicted(s, fit, sift)
    case = tomllib.loads(s["case_toml"])
    deck, vib = case["deck"], case["vibration"]
    alpha, beta = math.radians(deck["incline_deg"]), math.radians(vib["angle_deg"])
    w = 2 * math.pi * vib["frequency_hz"]
    a = min(deck["aperture_x_mm"], deck["aperture_y_mm"])
    cls = s["classes"]
    d = [c["diameter_mm"] for c in cls]
    e = [1 - c["percent_passing"] / 100 for c in cls]
    d25, d50, d75 = (partition_size(d, e, x) for x in (0.25, 0.5, 0.75))
    # p per attempt at d/a = 0.86, interpolated in ln p
    r = [(c["diameter_mm"] / a, c["p_per_attempt"]) for c in cls if c.get("p_per_attempt", 0) > 0]
    p86 = float("nan")
    for (x0, p0), (x1, p1) in zip(r, r[1:]):
        if x0 <= 0.86 <= x1:
            p86 = math.exp(math.log(p0) + (0.86 - x0) / (x1 - x0) * (math.log(p1) - math.log(p0)))
    bed = s["bed"]
    holdup = bed["holdup_kg_m2"]
    return {
        "name": s["design"],
        "deck": f"{deck['aperture_x_mm']:g} × {deck['aperture_y_mm']:g}",
        "x": [
            case["feed"]["rate_kg_s"] / (deck["width_mm"] * 1e-3) / 2.3077,
            vib["amplitude_mm"] * 1e-3 * w * w * math.sin(beta) / (9.81 * math.cos(alpha)),
            vib["frequency_hz"],
            vib["angle_deg"],
            deck["incline_deg"],
        ],
        "d50_mm": d50,
        "d50_over_a": d50 / a,
        "ep_mm": (d75 - d25) / 2,
        "v": bed["mean_transport_speed_m_s"],
        "holdup": sum(holdup) / len(holdup),
        "fines_apm": cls[0]["attempts_per_m"],
        "p86": p86,
    }


def design_matrix(runs, key, log):
    decks = sorted({r["deck"] for r in runs})
    rows, y = [], []
    for r in runs:
        v = r[key]
        if not math.isfinite(v):
            continue
        z = [(x - lo) / (hi - lo) for x, (lo, hi) in zip(r["x"], RANGES.values())]
        rows.append(z + [1.0 if r["deck"] == dk else 0.0 for dk in decks])
        y.append(math.log(v) if log else v)
    return np.array(rows), np.array(y)


def ols(X, y):
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    dof = len(y) - X.shape[1]
    s2 = float(np.sum((y - X @ beta) ** 2) / dof)
    se = np.sqrt(np.diag(s2 * np.linalg.inv(X.T @ X)))
    return beta, se, dof, s2


def coverage(runs, quantities, n, rng):
    """Share of the effects' 95 % intervals that cover the truth on n synthetic sets per quantity."""
    hit = total = 0
    for _, key, log, *_ in quantities:
        X, y = design_matrix(runs, key, log)
        beta, _, dof, s2 = ols(X, y)
        t = t975(dof)
        for _ in range(n):
            b, se, _, _ = ols(X, X @ beta + rng.normal(0.0, math.sqrt(s2), len(y)))
            for k in range(len(RANGES)):
                hit += abs(b[k] - beta[k]) <= t * se[k]
                total += 1
    return hit, total


def effects(runs, key, log):
    X, y = design_matrix(runs, key, log)
    beta, se, dof, s2 = ols(X, y)
    t = t975(dof)
    return [(beta[k], t * se[k]) for k in range(len(RANGES))], dof, math.sqrt(s2)


QUANTITIES = [("d50 / a", "d50_over_a", False, "{:+.3f} ± {:.3f}", "{:+.3f}"),
              ("Ep (mm)", "ep_mm", False, "{:+.3f} ± {:.3f}", "{:+.3f}"),
              ("bed speed (ln)", "v", True, "{:+.2f} ± {:.2f}", "{:+.2f}"),
              ("mean holdup (ln)", "holdup", True, "{:+.2f} ± {:.2f}", "{:+.2f}"),
              ("fines' attempts per m (ln)", "fines_apm", True, "{:+.2f} ± {:.2f}", "{:+.2f}"),
              ("p per attempt at d/a 0.86 (ln)", "p86", True, "{:+.2f} ± {:.2f}", "{:+.2f}")]


def compare(paths, fit, sift):
    """The model's effects beside the DEM's, for the quantities a prediction gives."""
    dem = [run(p) for p in paths]
    model = [run(p, fit, sift) for p in paths]
    quantities = [q for q in QUANTITIES if q[1] in ("d50_over_a", "ep_mm", "fines_apm", "p86")]
    # A model of passings alone (the kinetic models, the response surface) predicts no attempts or p:
    # its mechanism columns are left out, and said so.
    absent = [q for q in quantities if all(math.isnan(m[q[1]]) for m in model)]
    quantities = [q for q in quantities if q not in absent]
    print(f"Model: {Path(fit).name} ({len(paths)} runs). DEM's effect ± 95 % interval / the model's "
          "(inside: the model's within the DEM's interval).\n")
    print("| change across the range of | " + " | ".join(q[0] for q in quantities) + " |")
    print("|---" * (len(quantities) + 1) + "|")
    tables = [(effects(dem, q[1], q[2]), effects(model, q[1], q[2])) for q in quantities]
    inside = 0
    for k, name in enumerate(RANGES):
        lo, hi = RANGES[name]
        cells = []
        for q, (d, m) in zip(quantities, tables):
            (b, ci), bm = d[0][k], m[0][k][0]
            ok = abs(bm - b) <= ci
            inside += ok
            cells.append(q[3].format(b, ci) + " / " + q[4].format(bm) + ("" if ok else " (outside)"))
        print(f"| {name} {lo:g}–{hi:g} | " + " | ".join(cells) + " |")
    print("| residual sd, DEM / model | " + " | ".join(f"{d[2]:.3g} / {m[2]:.3g}" for d, m in tables) + " |")
    print(f"\n{inside} of {len(RANGES) * len(quantities)} of the model's effects lie inside the DEM's interval.")
    if absent:
        print("The model predicts no " + " and no ".join(q[0] for q in absent) + ": left out.")


def main(args):
    checks = 0
    if args[:1] == ["--coverage"]:
        checks, args = int(args[1]), args[2:]
    if args[:1] == ["--model"]:
        fit, args = args[1], args[2:]
        sift = "build/apps/sift/sift"
        if args[:1] == ["--sift"]:
            sift, args = args[1], args[2:]
        compare(args, fit, sift)
        return
    runs = [run(p) for p in args]
    print("| run | deck (mm) | feed (×) | Γ_n | f (Hz) | β (°) | α (°) | d50 (mm) | d50 / a | Ep (mm) | "
          "bed speed (m/s) | mean holdup (kg/m²) | fines' attempts per m | p per attempt at d/a 0.86 |")
    print("|---" * 14 + "|")
    for r in runs:
        x = r["x"]
        print(f"| {r['name']} | {r['deck']} | {x[0]:.2f} | {x[1]:.2f} | {x[2]:.1f} | {x[3]:.0f} | {x[4]:.1f} | "
              f"{r['d50_mm']:.2f} | {r['d50_over_a']:.3f} | {r['ep_mm']:.3f} | {r['v']:.3f} | "
              f"{r['holdup']:.1f} | {r['fines_apm']:.1f} | {r['p86']:.4f} |")
    print()
    quantities = QUANTITIES
    print("| change across the range of | " + " | ".join(q[0] for q in quantities) + " |")
    print("|---" * (len(quantities) + 1) + "|")
    table = [effects(runs, q[1], q[2]) for q in quantities]
    for k, name in enumerate(RANGES):
        lo, hi = RANGES[name]
        print(f"| {name} {lo:g}–{hi:g} | " + " | ".join(q[3].format(*t[0][k]) for q, t in zip(quantities, table)) + " |")
    print("| residual sd (dof) | " + " | ".join(f"{t[2]:.3g} ({t[1]})" for t in table) + " |")
    if checks:
        hit, total = coverage(runs, quantities, checks, np.random.default_rng(2026))
        print(f"\nCoverage of the intervals on {checks} synthetic sets per quantity: {hit} of {total} "
              f"({100 * hit / total:.1f} %).")


if __name__ == "__main__":
    main(sys.argv[1:])
