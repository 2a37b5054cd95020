#!/usr/bin/env python3
"""Places the runs of the operating-space study (docs/study-operating-space.md) and writes their cases.

Usage: PYTHONPATH=build/python scripts/operating_design.py [--write]   (needs sift's Python package)

Five operating variables, each scaled to [0, 1] for the design:
  feed per metre of width  q  = 0.5 .. 3   x the aperture-shape study's 2.31 kg/s/m
  throw number             Gv = 1.1 .. 4   A w^2 sin(beta) / (g cos(alpha)), the normal throw number
  frequency                f  = 15 .. 30   Hz (the amplitude follows from Gv, f, beta and alpha)
  stroke angle             beta = 30 .. 60 deg to the deck
  incline                  alpha = 5 .. 25 deg
and a sixth, the deck, with four levels: the base deck (3.5 mm square), the along-flow slot ay7, the
across-flow slot ax7, and a 5.5 mm square deck on which the 4 and 5 mm classes are near-mesh.

The design is a maximin Latin hypercube of 16 points (the best of many random hypercubes by the smallest
distance between two points, with the deck as a sixth coordinate cut into four equal levels, so that each
deck gets four points spread over the operating space), restricted to points whose estimated cost is at
most MAX_COST times the base case's. The cost estimate: the load on the deck, q over the bed's speed by
the conveying law of shape-conveyed at its default bed friction (sift.conveying_speed; 0.28 m/s for the
base case, whose DEM bed moves at 0.30), times the simulated time the run needs: a steady window from
twice the law's time over the deck (the bed must fill it from the feed end, coarse last) plus a window
long enough for 1,000 of the coarsest passable class. It keeps out of the design the slow corner (low
incline, low throw, high feed) where the bed is deep and slow and one simulated second costs up to 25
times the base case's; docs/study-operating-space.md says what that leaves out.

A first design (2026-12-24, session 1) estimated the speed from a point mass with a correction through two
DEM beds and started its window at 1.75 x that time: on shallow decks it over-estimated the speed by up to
2.6x, and its first slow runs (7.8 deg and 5.4 deg) were still filling their decks at the end (outflow 74
and 59 % of the feed). Of it only op02_sq5p5, which ran steady, is kept, as a seventeenth run.

The lower throw bound is 1.1, not 1: below Gv = 1 nothing leaves the plate and at 5 deg incline the bed
barely moves (a pilot at Gv = 1, 5 deg, 3x feed had conveyed nothing in 1 s).

Without --write it prints the design; with it, it writes data/cases/operating/*.toml and
data/studies/operating-space.toml. The seed is fixed, so the design is reproducible.

--augment N (2026-12-25) places N more runs, as many on each deck, where the first 17 left the widest
gaps: one at a time, the candidate (of many random points within AUGMENT_COST) that most lowers the mean
distance from the study's domain to its nearest run, by the design's own distance (the five variables in
[0, 1] and the deck as a sixth). With
--write it writes their cases (os17_... on) and data/studies/operating-space-b.toml, a study of its own:
the first study's run files are not kept, and `sift study` would re-run a study whose runs it cannot find.
"""
import math
import random
import sys
from pathlib import Path

import sift

ROOT = Path(__file__).resolve().parent.parent
G = 9.81
BASE_FEED_KG_S_M = 2.31
RUNS = 16
MAX_COST = 2.5
AUGMENT_COST = 1.2  # the second batch is run within one working session
SEED = 20261224

# name, aperture_x_mm, aperture_y_mm, bar_x_mm, bar_y_mm, width_mm, template case
DECKS = [
    ("base", 3.5, 3.5, 3.0, 3.0, 65.0, "base.toml"),
    ("ay7", 3.5, 7.0, 3.0, 6.0, 65.0, "series_ay7.toml"),
    ("ax7", 7.0, 3.5, 6.0, 3.0, 65.0, "series_ax7.toml"),
    ("sq5p5", 5.5, 5.5, 3.0, 3.0, 68.0, "base.toml"),
]
RANGES = {"q": (0.5, 3.0), "gv": (1.1, 4.0), "f": (15.0, 30.0), "beta": (30.0, 60.0), "alpha": (5.0, 25.0)}
DENSITY = 2500.0
DIAMETERS_MM = [1, 1.5, 2, 2.5, 3, 3.25, 4, 5]
TRAVEL_M = 0.57  # deck length minus the feed zone's centre


def amplitude_m(gv, f, beta, alpha):
    w = 2 * math.pi * f
    return gv * G * math.cos(math.radians(alpha)) / (w * w * math.sin(math.radians(beta)))


def bed_speed(amplitude, f, beta, alpha):
    """The bed's speed over the deck by the conveying law of shape-conveyed at its default bed_friction
    0.25 (docs/models.md, "Operating conditions"; 0 when the bed stalls)."""
    return sift.conveying_speed(amplitude * 1e3, f, beta, alpha, 0.25, TRAVEL_M)


V_BASE = bed_speed(1e-3, 20, 45, 15)


def passable_largest_mm(deck):
    smallest_side = min(deck[1], deck[2])
    return max(d for d in DIAMETERS_MM if d < smallest_side)


def timing(point, deck):
    """steady_from_s, end_time_s and the estimated cost relative to the base case's 9 s run."""
    q, gv, f, beta, alpha = point
    v = bed_speed(amplitude_m(gv, f, beta, alpha), f, beta, alpha)
    if v <= 0:
        return math.inf, math.inf, math.inf, v
    steady = max(1.5, 2.0 * TRAVEL_M / v)
    width = deck[5] * 1e-3
    d = passable_largest_mm(deck) * 1e-3
    count_rate = q * BASE_FEED_KG_S_M * width * 0.125 / (DENSITY * math.pi / 6 * d**3)
    window = min(10.0, max(4.0, 1.15 * 1000 / count_rate))
    end = steady + window
    cost = q * (V_BASE / v) * (width / 0.065) * end / 9.0
    return steady, end, cost, v


def scaled(u, key):
    lo, hi = RANGES[key]
    return lo + u * (hi - lo)


def units_of(point, deck_index):
    return [(v - RANGES[k][0]) / (RANGES[k][1] - RANGES[k][0]) for v, k in zip(point, RANGES)] + [
        (deck_index + 0.5) / len(DECKS)]


def augment(n, placed):
    """n more (point, deck, timing, coverage) rows against `placed` (unit coordinates): one at a time, the
    candidate that most lowers the mean distance from a cloud of points filling the study's domain (every
    point within MAX_COST) to its nearest run. Maximin against the runs alone would put every new run in a
    corner of the box, where the domain is thinnest; the mean distance fills the gaps a held-out design
    falls into."""
    import numpy as np

    rng = random.Random(SEED + 1)
    keys = list(RANGES)

    def draw(deck_index, limit, count):
        out = []
        while len(out) < count:
            u = [rng.random() for _ in keys] + [(deck_index + 0.5) / len(DECKS)]
            point = [scaled(u[j], k) for j, k in enumerate(keys)]
            t = timing(point, DECKS[deck_index])
            if t[2] <= limit:
                out.append((u, point, t))
        return out

    cloud = np.array([c[0] for d in range(len(DECKS)) for c in draw(d, MAX_COST, 1500)])
    runs = np.array(placed)
    nearest = np.min(np.linalg.norm(cloud[:, None, :] - runs[None, :, :], axis=2), axis=1)
    rows = []
    for i in range(n):
        deck_index = i % len(DECKS)
        candidates = draw(deck_index, AUGMENT_COST, 1500)
        cu = np.array([c[0] for c in candidates])
        to_cloud = np.linalg.norm(cloud[:, None, :] - cu[None, :, :], axis=2)  # cloud x candidates
        mean_after = np.minimum(nearest[:, None], to_cloud).mean(axis=0)
        best = int(np.argmin(mean_after))
        nearest = np.minimum(nearest, to_cloud[:, best])
        u, point, t = candidates[best]
        rows.append((point, DECKS[deck_index], t, float(mean_after[best])))
    return rows


def design():
    rng = random.Random(SEED)
    keys = list(RANGES)
    best, best_score = None, -1.0
    for _ in range(20000):
        cols = []
        for _ in range(len(keys) + 1):
            perm = list(range(RUNS))
            rng.shuffle(perm)
            cols.append([(p + rng.random()) / RUNS for p in perm])
        units = [[cols[j][i] for j in range(len(keys) + 1)] for i in range(RUNS)]
        ok = True
        for u in units:
            point = [scaled(u[j], k) for j, k in enumerate(keys)]
            if timing(point, DECKS[min(3, int(u[-1] * 4))])[2] > MAX_COST:
                ok = False
                break
        if not ok:
            continue
        score = min(math.dist(a, b) for i, a in enumerate(units) for b in units[i + 1 :])
        if score > best_score:
            best, best_score = units, score
    if best is None:
        raise SystemExit("no hypercube met the cost limit")
    rows = []
    for u in best:
        point = [scaled(u[j], k) for j, k in enumerate(keys)]
        deck = DECKS[min(3, int(u[-1] * 4))]
        rows.append((point, deck, timing(point, deck)))
    # the cheapest first: the study spans sessions, and what finishes in one is committed in it
    rows.sort(key=lambda r: r[2][2])
    return rows, best_score, best


def set_key(text, section, key, value, comment):
    lines = text.splitlines()
    current = None
    for i, line in enumerate(lines):
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            current = s.strip("[]")
        elif current == section and s.split("=")[0].strip() == key:
            lines[i] = f"{key} = {value}" + (f"   # {comment}" if comment else "")
            return "\n".join(lines) + "\n"
    raise KeyError(f"{section}.{key}")


def case_text(idx, point, deck, t, of=RUNS):
    q, gv, f, beta, alpha = point
    name, ax, ay, bx, by, width, template = deck
    text = (ROOT / "data/cases" / template).read_text()
    body = text[text.index("[deck]") :]
    amp = amplitude_m(gv, f, beta, alpha)
    rate = q * BASE_FEED_KG_S_M * width * 1e-3
    label = f"os{idx:02d}_{name}"
    body = set_key(body, "deck", "name", f'"{label}"', "")
    for key, value in (("aperture_x_mm", ax), ("aperture_y_mm", ay), ("bar_x_mm", bx), ("bar_y_mm", by)):
        body = set_key(body, "deck", key, f"{value:g}", "")
    body = set_key(body, "deck", "width_mm", f"{width:g}", "periodic across; a whole number of pitches")
    body = set_key(body, "deck", "incline_deg", f"{alpha:.2f}", "design point")
    body = set_key(body, "vibration", "amplitude_mm", f"{amp * 1e3:.4f}", f"normal throw number {gv:.3f}")
    body = set_key(body, "vibration", "frequency_hz", f"{f:.2f}", "design point")
    body = set_key(body, "vibration", "angle_deg", f"{beta:.2f}", "design point")
    body = set_key(body, "feed", "rate_kg_s", f"{rate:.5f}", f"{q:.3f} x 2.31 kg/s per metre of width")
    body = set_key(body, "run", "end_time_s", f"{t[1]:.1f}", "cap; the stop rule ends the run when answered")
    body = set_key(body, "run", "steady_from_s", f"{t[0]:.1f}", "2 x the conveying law's time over the deck")
    body = body.replace("seed = 1\n", "seed = 1\nstop_when_ci_pp = 3   # every passable class known to +-3 % points\n")
    header = (
        f"# Operating-space study, design point {idx} of {of} (scripts/operating_design.py; "
        "docs/study-operating-space.md):\n"
        f"# feed {q:.3f} x 2.31 kg/s/m, normal throw number {gv:.3f}, {f:.2f} Hz, stroke {beta:.2f} deg, "
        f"incline {alpha:.2f} deg, on the {name} deck.\n"
        "# Everything else is the aperture-shape study's (data/cases/base.toml gives the reasons).\n"
    )
    return label, header + body


# op02_sq5p5, kept from the first design: feed, throw number, frequency, stroke, incline; the sq5p5 deck
OP02 = ([2.785, 2.155, 25.20, 47.80, 15.64], 3)


def main_augment(n):
    _, _, units = design()
    placed = [list(u[:-1]) + [(min(3, int(u[-1] * 4)) + 0.5) / len(DECKS)] for u in units]
    placed.append(units_of(*OP02))
    rows = augment(n, placed)
    print("idx deck     q     Gv     f    beta  alpha  A_mm   v_est  steady  end   cost  mean distance after")
    for i, (p, deck, t, dist) in enumerate(rows, RUNS + 1):
        amp = amplitude_m(p[1], p[2], p[3], p[4]) * 1e3
        print(f"{i:3d} {deck[0]:6s} {p[0]:5.2f} {p[1]:5.2f} {p[2]:5.1f} {p[3]:5.1f} {p[4]:5.1f} {amp:5.2f} "
              f"{t[3]:6.3f} {t[0]:6.1f} {t[1]:5.1f} {t[2]:5.2f}  {dist:.3f}")
    print(f"# total estimated cost {sum(r[2][2] for r in rows):.1f} base-case runs")
    if "--write" in sys.argv:
        out = ROOT / "data/cases/operating"
        study = [
            "# The operating-space study's second batch (docs/study-operating-space.md): runs placed by",
            "# scripts/operating_design.py --augment where the first 17 left the widest gaps. Every run has",
            "# the stop rule at +-3 % points. `sift study data/studies/operating-space-b.toml -o DIR`.",
            "[study]",
            'name = "operating-space-b"',
            "",
        ]
        last = RUNS + len(rows)
        for i, (p, deck, t, _) in enumerate(rows, RUNS + 1):
            label, text = case_text(i, p, deck, t, last)
            (out / f"{label}.toml").write_text(text)
            study += ["[[runs]]", f'case = "../cases/operating/{label}.toml"', ""]
        (ROOT / "data/studies/operating-space-b.toml").write_text("\n".join(study))


def main():
    if "--augment" in sys.argv:
        main_augment(int(sys.argv[sys.argv.index("--augment") + 1]))
        return
    rows, score, _ = design()
    print(f"# maximin distance {score:.3f}; base-case bed speed by the conveying law {V_BASE:.3f} m/s")
    print("idx deck     q     Gv     f    beta  alpha  A_mm   v_est  steady  end   cost")
    total = 0.0
    for i, (p, deck, t) in enumerate(rows, 1):
        total += t[2]
        amp = amplitude_m(p[1], p[2], p[3], p[4]) * 1e3
        print(f"{i:3d} {deck[0]:6s} {p[0]:5.2f} {p[1]:5.2f} {p[2]:5.1f} {p[3]:5.1f} {p[4]:5.1f} {amp:5.2f} "
              f"{t[3]:6.3f} {t[0]:6.1f} {t[1]:5.1f} {t[2]:5.2f}")
    print(f"# total estimated cost {total:.1f} base-case runs")
    if "--write" in sys.argv:
        out = ROOT / "data/cases/operating"
        out.mkdir(parents=True, exist_ok=True)
        for old in out.glob("os*.toml"):
            old.unlink()
        study = [
            "# The operating-space study (docs/study-operating-space.md): 16 runs placed by a maximin Latin",
            "# hypercube over feed per width, throw number, frequency, stroke angle and incline, on four decks",
            "# (scripts/operating_design.py writes this file and the cases). Every run has the stop rule at",
            "# +-3 % points. `sift study data/studies/operating-space.toml -o DIR`.",
            "[study]",
            'name = "operating-space"',
            "",
        ]
        for i, (p, deck, t) in enumerate(rows, 1):
            label, text = case_text(i, p, deck, t)
            (out / f"{label}.toml").write_text(text)
            study += ["[[runs]]", f'case = "../cases/operating/{label}.toml"', ""]
        study += ["# Kept from the first design (its window was steady): the 5.5 mm deck at 2.8 x feed.",
                  "[[runs]]", 'case = "../cases/operating/op02_sq5p5.toml"', ""]
        (ROOT / "data/studies/operating-space.toml").write_text("\n".join(study))


if __name__ == "__main__":
    main()
