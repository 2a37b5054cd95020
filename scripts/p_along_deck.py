#!/usr/bin/env python3
"""The DEM's p per attempt along the deck, and the shape law's exponent it implies under each segment's
load (docs/study-operating-space.md, "p along the deck"; docs/models.md, "Operating conditions", item 7).

Usage: PYTHONPATH=build/python scripts/p_along_deck.py RUN.h5...   (prints Markdown; needs run files, whose
attempt tables the summaries do not carry)

Per run, over the attempts begun in the steady window: per class and deck segment, p = passes / closed
attempts (segments with fewer than 200 attempts left out). For the near-mesh classes (0.6 < d / a_min <
1) each segment's p gives the exponent the shape law would need there, k_eff = ln(p / OA) / ln f (f = (1 -
d/a_x)(1 - d/a_y)), beside the bed's holdup in that segment (the run's bed quantities). The last table is
the least-squares line of ln k_eff on the holdup L over every such point: ln k_eff = ln k_0 - L / L_p, the
form of the model's pressing_load L_p. The classes' survivors select the particles that pass less (the
frailty), which raises the later segments' k_eff too, so L_p read this way is a lower bound on the
model's.
"""
import math
import sys

import numpy as np

import sift

SEGMENT_MIN_ATTEMPTS = 200


def segment_p(run):
    summary = run.json
    deck = tomllib_deck(summary)
    length_m = deck["length_mm"] / 1000.0
    n_seg = summary["segments"]
    a = run.attempts
    a = a[(a.time_s >= summary["steady_from_s"]) & (a.outcome != "open")]
    seg = np.clip((a.y / (length_m / n_seg)).astype(int), 0, n_seg - 1)
    out = {}
    for c, cls in enumerate(summary["classes"]):
        row = []
        for s in range(n_seg):
            m = (a.size_class == c) & (seg == s)
            n = int(m.sum())
            row.append(float((a.outcome[m] == "pass").sum()) / n if n >= SEGMENT_MIN_ATTEMPTS else None)
        out[cls["diameter_mm"]] = row
    return deck, out


def tomllib_deck(summary):
    import tomllib
    return tomllib.loads(summary["case_toml"])["deck"]


def main():
    points = []
    for path in sys.argv[1:]:
        run = sift.read_run(path)
        summary = run.json
        deck = tomllib_deck(summary)
        ax, ay = deck["aperture_x_mm"], deck["aperture_y_mm"]
        oa = ax * ay / ((ax + deck["bar_x_mm"]) * (ay + deck["bar_y_mm"]))
        by_class = segment_p(run)[1]
        holdup = list(run.bed["holdup_kg_m2"])
        print(f"### {summary['design']}\n")
        print("| d (mm) | " + " | ".join(f"seg {k + 1}" for k in range(len(holdup))) + " |")
        print("|---|" + "---|" * len(holdup))
        print("| holdup (kg/m²) | " + " | ".join(f"{h:.2f}" for h in holdup) + " |")
        for d, row in by_class.items():
            if d >= min(ax, ay):
                continue
            print(f"| {d:g} | " + " | ".join("–" if p is None else f"{p:.3f}" for p in row) + " |")
            if d / min(ax, ay) > 0.6:
                lnf = math.log((1 - d / ax) * (1 - d / ay))
                for p, h in zip(row, holdup):
                    if p and p > 0 and math.isfinite(h):
                        points.append((h, math.log(p / oa) / lnf))
        print()
    if len(points) >= 3:
        x = np.array([p[0] for p in points])
        y = np.log(np.array([max(p[1], 1e-3) for p in points]))
        slope, icpt = np.polyfit(x, y, 1)
        print(f"ln k_eff = ln k_0 - L / L_p over {len(points)} near-mesh class segments: "
              f"k_0 = {math.exp(icpt):.2f}, L_p = {-1 / slope:.2f} kg/m² "
              f"(RMS residual in ln k_eff {np.sqrt(np.mean((icpt + slope * x - y) ** 2)):.2f})")


if __name__ == "__main__":
    main()
