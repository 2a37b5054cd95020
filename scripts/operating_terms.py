#!/usr/bin/env python3
"""What the operating-space study's DEM runs say about each term of shape-conveyed (docs/models.md,
"Operating conditions"; docs/study-operating-space.md).

Usage: PYTHONPATH=build/python scripts/operating_terms.py SUMMARY.json...   (prints Markdown)

Per run, from its summary (`sift attempts --json`, with the bed of docs/physics.md "Bed quantities"):
  - transport: the bed's measured speed (holdup-weighted, `bed.mean_transport_speed_m_s`) against the
    conveying law's at one bed friction, 0.25 (sift.conveying_speed over the deck from the feed point), and
    the friction at which the law gives the DEM's speed (bisection; the law's speed falls as the friction
    rises where it matters), with the incline's tangent beside it;
  - load: the bed's mean holdup (kg/m2) and the load the model's definition gives from the measured speed,
    q / v (feed per width over speed: the feed end's load, the most the deck carries);
  - attempts: the fines' attempts per metre (the finest class, with its interval) over f / v_measured, the
    thin-bed rate per impact, kappa_eff = attempts_per_m v / f: about 1 in a thin bed, falling as the bed
    crowds;
  - size: the coarsest class's attempts per metre over the finest's, 1 when every size reaches the deck
    alike, below 1 when the coarse ride on top.
Runs whose window is not steady (outflow not within 5 % of the feed) are marked; a run without a bed
(summaries written before the bed quantities) shows dashes.
"""
import json
import math
import sys
import tomllib

import sift

TRAVEL_M = 0.57  # deck length minus the feed zone's centre, as in scripts/operating_design.py


def fmt(x, spec):
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def matching_friction(vib, incline_deg, v):
    """The bed friction at which the conveying law's speed is the DEM's v (bisection on [0.01, 1])."""
    speed = lambda mu: sift.conveying_speed(vib["amplitude_mm"], vib["frequency_hz"], vib["angle_deg"],
                                            incline_deg, mu, TRAVEL_M)
    lo, hi = 0.01, 1.0
    if not v or not (speed(hi) <= v <= speed(lo)):
        return None
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if speed(mid) > v else (lo, mid)
    return 0.5 * (lo + hi)


def row(path):
    s = json.load(open(path, encoding="utf-8"))
    case = tomllib.loads(s["case_toml"])
    deck, vib = case["deck"], case["vibration"]
    alpha, beta = math.radians(deck["incline_deg"]), math.radians(vib["angle_deg"])
    w = 2 * math.pi * vib["frequency_hz"]
    throw = vib["amplitude_mm"] * 1e-3 * w * w * math.sin(beta) / (9.81 * math.cos(alpha))
    q = case["feed"]["rate_kg_s"] / (deck["width_mm"] * 1e-3)
    law = sift.conveying_speed(vib["amplitude_mm"], vib["frequency_hz"], vib["angle_deg"], deck["incline_deg"],
                               0.25, TRAVEL_M)
    bed = s.get("bed") or {}
    v = bed.get("mean_transport_speed_m_s")
    holdup = [x for x in bed.get("holdup_kg_m2", []) if x is not None]
    classes = [c for c in s["classes"] if c.get("attempts_per_m")]
    fine, coarse = (classes[0], classes[-1]) if classes else (None, None)
    kappa = fine["attempts_per_m"] * v / vib["frequency_hz"] if fine and v else None
    size = coarse["attempts_per_m"] / fine["attempts_per_m"] if fine else None
    steady = s["steady_window"]["steady_within_5_percent"]
    mu = matching_friction(vib, deck["incline_deg"], v)
    return (f"| {s['design']}{'' if steady else ' (not steady)'} | {q:.2f} | {throw:.2f} | {deck['incline_deg']:.1f} | "
            f"{fmt(v, '.3f')} | {law:.3f} | {fmt(mu, '.3f')} | {math.tan(alpha):.3f} | {fmt(sum(holdup) / len(holdup) if holdup else None, '.1f')} | "
            f"{fmt(q / v if v else None, '.1f')} | {fmt(fine['attempts_per_m'] if fine else None, '.1f')} | "
            f"{fmt(kappa, '.2f')} | {fmt(size, '.2f')} |")


def main(paths):
    print("| run | feed (kg/s per m) | Γ_n | α (°) | bed speed, DEM (m/s) | conveying law at friction 0.25 (m/s) | "
          "friction giving the DEM's speed | tan α | mean holdup (kg/m²) | q / v (kg/m²) | fines' attempts per m | κ_eff = λ v / f | "
          "coarsest / finest attempts per m |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for p in paths:
        print(row(p))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    main(sys.argv[1:])
