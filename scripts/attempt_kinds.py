#!/usr/bin/env python3
"""What the DEM's landings and crossings say (docs/study-operating-space.md, "Landings and crossings"): per run
summary that tells the kinds apart, the share of attempts that are crossings, each kind's attempts per metre
for the finest class, p per attempt of each kind for the near-mesh class (the largest passable one) and the
share of its passes that were crossings, beside what the
conveying law gives at the fitted friction: impacts per metre n / v (v the DEM bed's speed) and holes crossed
per metre, as the slip on the plate per metre over the pitch along the flow and as the model counts them, the
share of the time not in flight over the pitch.

Usage: PYTHONPATH=build/python scripts/attempt_kinds.py FIT.json SUMMARY.json ...  (FIT: a shape-conveyed fit,
for its friction). Prints Markdown.
"""
import json
import math
import sys
import tomllib

import sift


def main():
    fit = json.load(open(sys.argv[1]))
    par = {k: v["value"] for k, v in fit["parameters"].items()}
    mu15, mu1 = par["bed_friction"], par["friction_per_tan_incline"]
    print("| run | Γ_n | incline (°) | crossings (% of attempts) | landings/m, 1 mm (DEM / law n/v) | "
          "crossings/m, 1 mm (DEM / law slip/p_y / (1 - phi)/p_y) | near mesh d (mm) | p per landing | "
          "p per crossing | near-mesh passes by crossing (%) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for path in sys.argv[2:]:
        s = json.load(open(path))
        cls = s["classes"]
        if cls[0].get("landings") is None:
            continue
        case = tomllib.loads(s["case_toml"])
        deck, vib = case["deck"], case["vibration"]
        incline = deck.get("incline_deg", 15.0)
        mu = max(0.01, mu15 + mu1 * (math.tan(math.radians(incline)) - math.tan(math.radians(15.0))))
        m = sift.conveying_motion(vib["amplitude_mm"], vib["frequency_hz"], vib["angle_deg"], incline, mu,
                                  deck.get("length_mm", 600) / 1000)
        pitch_y = (deck["aperture_y_mm"] + deck["bar_y_mm"]) / 1000
        v = s["bed"]["mean_transport_speed_m_s"] if s.get("bed") else m["speed_m_s"]
        crossings = sum(c["crossings"] for c in cls)
        attempts = sum(c["attempts"] for c in cls)
        smaller = min(deck["aperture_x_mm"], deck["aperture_y_mm"])
        near = max((c for c in cls if c["diameter_mm"] < smaller), key=lambda c: c["diameter_mm"])
        fine = cls[0]

        def num(x, f="{:.3g}"):
            return "–" if x is None else f.format(x)

        print(f"| {s['design']} | {m['normal_throw_number']:.2f} | {incline:.1f} | {100 * crossings / attempts:.1f} | "
              f"{num(fine['landings_per_m'])} / {num(m['impacts_per_s'] / v)} | "
              f"{num(fine['crossings_per_m'])} / {num(m['slip_per_m'] / pitch_y)} / "
              f"{num((1 - m['flight_fraction']) / pitch_y)} | {near['diameter_mm']:g} | "
              f"{num(near['p_landing'])} | {num(near['p_crossing'])} | "
              f"{num(100 * near['crossing_passes'] / near['passes'] if near['passes'] else None, '{:.1f}')} |")


if __name__ == "__main__":
    main()
