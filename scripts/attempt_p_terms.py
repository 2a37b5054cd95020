#!/usr/bin/env python3
"""What the DEM's p per attempt follows (docs/study-operating-space.md, "What the DEM's p per attempt
follows"; docs/models.md, "Operating conditions", items 4-5).

Usage: PYTHONPATH=build/python scripts/attempt_p_terms.py SUMMARY.json...   (prints Markdown)

Over the near-mesh class points of the runs (0.3 < d / a_min < 1, at least 200 attempts and 20 passes),
least squares of ln(p / OA) on the shape law's terms, ln f and ln(a_y / a_x) ln f (f = (1 - d/a_x)(1 -
d/a_y), the law ln p = ln OA + k r^-s ln f linearised in s), then with each candidate term added: the
conveying law's closing speed at landing ln u (sift.conveying_motion's impact_speed_m_s, at the bed
friction 0.25 and the deck's incline), the normal throw number, the incline's tangent, the bed's mean
holdup, the law's transport speed ln v and the aperture's interaction with the size factor, ln(a_min /
3.5 mm) ln f (candidates that shape-conveyed does not carry: docs/study-operating-space.md). Prints each
fit's coefficients and the RMS residual in ln p: the terms that take the scatter down are the ones the
DEM's p responds to.
"""
import json
import math
import sys
import tomllib

import numpy as np

import sift


def points(paths):
    out = []
    for path in paths:
        with open(path) as f:
            s = json.load(f)
        case = tomllib.loads(s["case_toml"])
        deck, vib = case["deck"], case["vibration"]
        ax, ay = deck["aperture_x_mm"], deck["aperture_y_mm"]
        oa = ax * ay / ((ax + deck["bar_x_mm"]) * (ay + deck["bar_y_mm"]))
        motion = sift.conveying_motion(vib["amplitude_mm"], vib["frequency_hz"], vib["angle_deg"],
                                       deck["incline_deg"])
        bed = s.get("bed") or {}
        holdup = float(np.mean(bed["holdup_kg_m2"])) if bed.get("holdup_kg_m2") else float("nan")
        for c in s["classes"]:
            d = c["diameter_mm"]
            if not 0.3 < d / min(ax, ay) < 1 or c["attempts"] < 200 or c["passes"] < 20:
                continue
            lnf = math.log((1 - d / ax) * (1 - d / ay))
            out.append({"y": math.log(c["p_per_attempt"] / oa), "ln f": lnf, "ln r ln f": math.log(ay / ax) * lnf,
                        "ln u": math.log(max(motion["impact_speed_m_s"], 1e-3)),
                        "throw": motion["normal_throw_number"],
                        "tan incline": math.tan(math.radians(deck["incline_deg"])), "ln holdup": math.log(holdup),
                        "ln v": math.log(max(motion["speed_m_s"], 1e-3)),
                        "ln a ln f": math.log(min(ax, ay) / 3.5) * lnf})
    return out


def fit(rows, terms):
    rows = [r for r in rows if all(math.isfinite(r[t]) for t in terms)]
    a = np.column_stack([np.ones(len(rows))] + [[r[t] for r in rows] for t in terms])
    y = np.array([r["y"] for r in rows])
    beta = np.linalg.lstsq(a, y, rcond=None)[0]
    return beta, math.sqrt(float(np.mean((a @ beta - y) ** 2))), len(rows)


def main():
    rows = points(sys.argv[1:])
    law = ["ln f", "ln r ln f"]
    print(f"{len(rows)} near-mesh class points from {len(sys.argv) - 1} runs\n")
    print("| terms | points | RMS residual in ln p | coefficients (intercept first) |")
    print("|---|---|---|---|")
    for extra in [[], ["throw"], ["ln u"], ["tan incline"], ["ln holdup"], ["ln u", "tan incline"],
                  ["ln u", "tan incline", "ln holdup"], ["ln v"], ["ln u", "ln v"],
                  ["ln u", "tan incline", "ln a ln f"], ["ln u", "ln v", "ln a ln f"]]:
        beta, rms, n = fit(rows, law + extra)
        print(f"| {' + '.join(law + extra)} | {n} | {rms:.3f} | {', '.join(f'{b:.2f}' for b in beta)} |")


if __name__ == "__main__":
    main()
