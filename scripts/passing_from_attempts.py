#!/usr/bin/env python3
"""How far a DEM run's own attempt statistics explain its passings (docs/study-operating-space.md,
"What the attempts explain"): the floor of every attempts-times-p model.

Usage: scripts/passing_from_attempts.py SUMMARY.json...   (prints Markdown; --json for one JSON document)
       PYTHONPATH=build/python scripts/passing_from_attempts.py --runs RUN.h5...

Per size class of each run (`sift attempts --json` or a study summary), the cumulative hazard a particle
of mean frailty meets over the deck is H = sum over segments of (attempts per metre in the segment) x
(segment length) x (-ln(1 - p)), p the class's p per attempt over the steady window and the feed segment
counted half (its particles start along it). A homogeneous class passes 1 - exp(-H); a class whose
particles each carry their own factor a ~ Gamma(mean 1, variance c) on their hazard passes
1 - (1 + c H)^(-1/c). Over the class points (every class with at least 100 attempts) the script gives the
RMSE of that passing against the run's, for c on a grid, and the passable points (observed between 0.5
and 99.5 %) within 3 % points: what a model that predicted every class's attempts per metre and p per
attempt exactly would still miss, by the one number p standing for a class whose p varies along the deck
and between its particles.

With --along each segment's hazard takes that segment's own p per attempt (p_per_attempt_by_segment:
passes over closed attempts begun in the steady window there; the class's p where a segment has fewer
than 50 closed attempts, closed_attempts_by_segment): the floor of a model that carried p along the deck
exactly. Summaries written before 2026-12-25 lack the keys; --runs takes run files instead, whose
summary this build makes from the attempt table, so older runs get the same. A segment's p is already the survivors' there, so the frailty's
selection is partly in it, and the best c is smaller than with one p.
"""
import argparse
import json
import math
import sys
import tomllib

FRAILTIES = [0.0, 0.1, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.7, 1.0]


def class_points(summary, along=False):
    segments = summary["segments"]
    length_m = tomllib.loads(summary["case_toml"])["deck"]["length_mm"] / 1000.0
    points = []
    for c in summary["classes"]:
        if c["attempts"] < 100 or c["p_per_attempt"] is None:
            continue
        by_segment = c.get("attempts_per_m_by_segment") or [c["attempts_per_m"]] * segments
        seg_m = length_m / len(by_segment)
        ps = c.get("p_per_attempt_by_segment") if along else None
        counts = c.get("closed_attempts_by_segment") if along else None
        ps = [p if n and n >= SEGMENT_MIN_ATTEMPTS else None for p, n in zip(ps, counts)] if ps and counts else None
        ps = ps or [None] * len(by_segment)
        hazard = 0.0
        for k, (rate, p) in enumerate(zip(by_segment, ps)):
            p = c["p_per_attempt"] if p is None else p
            hazard += (rate or 0.0) * seg_m * (0.5 if k == 0 else 1.0) * -math.log1p(-min(p, 1 - 1e-12))
        points.append({"design": summary["design"], "diameter_mm": c["diameter_mm"],
                       "observed_percent": c["percent_passing"], "hazard": hazard})
    return points


SEGMENT_MIN_ATTEMPTS = 50  # a segment's own p over fewer closed attempts is too noisy: the class's instead


def run_points(path):
    """A run file's points with p along the deck: its summary as this build makes it (sift.read_run),
    which carries p_per_attempt_by_segment whatever build wrote the file."""
    import sift

    return class_points(sift.read_run(path).json, along=True)


def passing(hazard, c):
    return 1.0 - (math.exp(-hazard) if c == 0 else (1.0 + c * hazard) ** (-1.0 / c))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("summaries", nargs="+")
    ap.add_argument("--runs", action="store_true", help="the inputs are run files: p per segment")
    ap.add_argument("--along", action="store_true",
                    help="each segment's p from the summaries' p_per_attempt_by_segment (written since 2026-12-25)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    points = []
    for path in a.summaries:
        if a.runs:
            points += run_points(path)
            continue
        with open(path) as f:
            points += class_points(json.load(f), a.along)
    rows = []
    for c in FRAILTIES:
        err = [100.0 * passing(p["hazard"], c) - p["observed_percent"] for p in points]
        passable = [e for e, p in zip(err, points) if 0.5 < p["observed_percent"] < 99.5]
        rows.append({"frailty": c, "points": len(err), "rmse_pp": math.sqrt(sum(e * e for e in err) / len(err)),
                     "passable": len(passable),
                     "passable_rmse_pp": math.sqrt(sum(e * e for e in passable) / len(passable)),
                     "within_3pp": sum(abs(e) <= 3.0 for e in passable)})
    if a.json:
        json.dump({"runs": len(a.summaries), "by_frailty": rows}, sys.stdout, indent=1)
        print()
        return
    print(f"{len(a.summaries)} runs, {len(points)} class points\n")
    print("| frailty c | RMSE, all points (pp) | RMSE, passable (pp) | passable within 3 pp |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['frailty']:g} | {r['rmse_pp']:.2f} | {r['passable_rmse_pp']:.2f} | "
              f"{r['within_3pp']} of {r['passable']} |")


if __name__ == "__main__":
    main()
