#!/usr/bin/env python3
"""The time-step convergence table of docs/physics.md ("Time step").

Usage: scripts/timestep_table.py TIMESTEP_DIR [APERTURE_SHAPE_DIR]

TIMESTEP_DIR is the output of `sift study data/studies/timestep.toml -o DIR` (its summaries/*.json, the
`sift attempts --json` of each run); APERTURE_SHAPE_DIR (default data/studies/aperture-shape) gives the
runs at the automatic step (base-seed1, series_ay7-seed1) and the base case's second seed. Every quantity
is compared with the run at 0.5 x the automatic step:
  - % passing and p per attempt per passable class, with the 95 % interval of a difference between two
    runs from the runs' own intervals (which carry the measured dispersion, docs/physics.md "Intervals"):
    the difference is "within" when it lies inside it;
  - attempts per metre, mean residence time and the transport speed of the oversize (the coarsest class:
    deck length minus the feed zone's centre over its mean residence time), against the seed-to-seed
    difference of the same quantity on the base case (seed 1 against seed 2, both at the automatic step).
Prints Markdown; exits 0. A run that is not there yet is left out of its column.
"""
import json
import math
import sys
from pathlib import Path

Z95 = 1.959963984540054


def load(path):
    p = Path(path)
    return json.loads(p.read_text()) if p.is_file() else None


def case_value(case_toml, section, key, default=None):
    """A number from the echoed case text (the summary carries the case as TOML)."""
    current = None
    for raw in case_toml.splitlines():
        line = raw.split("#", 1)[0].strip()
        if line.startswith("["):
            current = line.strip("[]").strip()
        elif current == section and "=" in line:
            k, v = (s.strip() for s in line.split("=", 1))
            if k == key:
                return float(v)
    return default


def passable(run):
    a = min(case_value(run["case_toml"], "deck", "aperture_x_mm"), case_value(run["case_toml"], "deck", "aperture_y_mm"))
    return [c for c in run["classes"] if c["diameter_mm"] < a]


def half_width(c, key):
    lo, hi = c.get(key + "_ci_low"), c.get(key + "_ci_high")
    if lo is None or hi is None:
        return float("nan")
    return 0.5 * (hi - lo)


def transport_speed(run):
    coarse = max(run["classes"], key=lambda c: c["diameter_mm"])
    length = case_value(run["case_toml"], "deck", "length_mm") * 1e-3
    zone = (case_value(run["case_toml"], "feed", "zone_start_mm", 0) + 0.5 * case_value(run["case_toml"], "feed", "zone_length_mm", 50)) * 1e-3
    t = coarse.get("mean_residence_time_s")
    return (length - zone) / t if t else float("nan")


def fmt(x, spec="{:.3g}"):
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else spec.format(x)


def design_table(name, runs, seed_pair, wall):
    """runs: {factor: summary}; seed_pair: (seed1, seed2) of the base case at the automatic step."""
    ref = runs.get(0.5)
    if ref is None:
        print(f"\n{name}: the dt x 0.5 run is not there yet\n")
        return {}
    factors = sorted(f for f in runs if f != 0.5)
    out = {}
    print(f"\n### {name}: difference from dt x 0.5 (dt x 0.5 = {ref['time_step_s']:.4g} s)\n")
    head = "| quantity | d (mm) | dt x 0.5 | " + " | ".join(f"dt x {f:g}" for f in factors) + " | 95 % of a difference | base: seed 1 - seed 2 |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    s1, s2 = seed_pair
    for key, label, scale in (("percent_passing", "% passing", 1.0), ("p_per_attempt", "p per attempt", 1.0)):
        for c in passable(ref):
            d = c["diameter_mm"]
            row = [label, f"{d:g}", fmt(c[key] * scale, "{:.4g}")]
            hw_ref = half_width(c, key)
            bound = float("nan")
            for f in factors:
                cf = next((x for x in runs[f]["classes"] if x["diameter_mm"] == d), None)
                delta = cf[key] - c[key]
                hw = half_width(cf, key)
                bound = Z95 * math.hypot(hw_ref / Z95, hw / Z95)
                ok = abs(delta) <= bound
                out.setdefault(f, []).append(ok)
                row.append(("{:+.3g}" if key == "percent_passing" else "{:+.2g}").format(delta) + ("" if ok else " **!**"))
            row.append(fmt(bound, "±{:.2g}"))
            sc = lambda s: next((x for x in s["classes"] if x["diameter_mm"] == d), None)
            row.append(fmt(sc(s1)[key] - sc(s2)[key], "{:+.3g}") if s1 and s2 else "–")
            print("| " + " | ".join(row) + " |")
    # Quantities without an interval of their own: against the seed-to-seed difference.
    for key, label in (("attempts_per_m", "attempts per m"), ("mean_residence_time_s", "residence time (s)")):
        for c in passable(ref):
            d = c["diameter_mm"]
            row = [label, f"{d:g}", fmt(c[key], "{:.4g}")]
            for f in factors:
                cf = next((x for x in runs[f]["classes"] if x["diameter_mm"] == d), None)
                row.append("{:+.1%}".format(cf[key] / c[key] - 1))
            row.append("")
            if s1 and s2:
                a = next(x for x in s1["classes"] if x["diameter_mm"] == d)[key]
                b = next(x for x in s2["classes"] if x["diameter_mm"] == d)[key]
                row.append("{:+.1%}".format(a / b - 1))
            else:
                row.append("–")
            print("| " + " | ".join(row) + " |")
    row = ["transport speed (m/s)", "coarsest", fmt(transport_speed(ref), "{:.4g}")]
    for f in factors:
        row.append("{:+.1%}".format(transport_speed(runs[f]) / transport_speed(ref) - 1))
    row.append("")
    row.append("{:+.1%}".format(transport_speed(s1) / transport_speed(s2) - 1) if s1 and s2 else "–")
    print("| " + " | ".join(row) + " |")
    return out


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    ts = Path(sys.argv[1])
    ap = Path(sys.argv[2]) if len(sys.argv) > 2 else Path(__file__).resolve().parent.parent / "data/studies/aperture-shape"
    seed1, seed2 = load(ap / "summaries/base-seed1.json"), load(ap / "summaries/base-seed2.json")
    designs = {"base (3.5 x 3.5 mm)": ("base", "base-seed1.json"), "slot along the flow (3.5 x 7 mm)": ("ay7", "series_ay7-seed1.json")}
    wall = load(ts / "wall_s.json") or {}
    verdict = {}
    for title, (tag, automatic) in designs.items():
        runs = {}
        for f, t in ((0.5, "0p5"), (2.0, "2"), (4.0, "4")):
            s = load(ts / f"summaries/{tag}_dt{t}-seed1.json")
            if s:
                runs[f] = s
        auto = load(ap / "summaries" / automatic)
        if auto:
            runs[1.0] = auto
        for f, ok in design_table(title, runs, (seed1, seed2), wall).items():
            verdict.setdefault(f, []).extend(ok)
    print("\n### Verdict\n")
    for f in sorted(verdict):
        ok = verdict[f]
        print(f"- dt x {f:g}: {sum(ok)} of {len(ok)} class differences (% passing and p per attempt) within the 95 % interval of a difference")
    if wall:
        print("\n### Wall time per run (s, 1 thread)\n")
        for n, w in sorted(wall.items()):
            print(f"- {n}: {w:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
