#!/usr/bin/env python3
"""The acceptance figures of a fit's leave-one-design-out check (issue 22 item 5; docs/study-operating-space.md,
"Acceptance"): the held-out RMSE of % passing over every class point (and over the passable ones), the passable class points (observed
between 0.5 and 99.5 % passing) within 3 % points, and d50 within 0.1 mm and Ep within 20 % where both the
observed and the held-out predicted partition curves bracket the level. d50, d25 and d75 are read off each
curve (fraction to oversize against d) by linear interpolation between the classes; Ep = (d75 - d25) / 2.

Usage: scripts/acceptance.py FIT.json [--groups NAME=PREFIX,PREFIX ...]  (a fit written by `sift fit`, with its
leave_one_out). Prints Markdown; --json prints the figures as one JSON document instead.
"""
import argparse
import json
import math
import sys


def level(d, oversize, q):
    """d where the partition curve (ascending in d) first reaches q; None when it does not bracket q."""
    for k in range(len(d) - 1):
        a, b = oversize[k], oversize[k + 1]
        if (a - q) * (b - q) <= 0 and a != b:
            return d[k] + (q - a) / (b - a) * (d[k + 1] - d[k])
    return None


def partition(per_class, key):
    d = [c["diameter_mm"] for c in per_class]
    return d, [1.0 - c[key] / 100.0 for c in per_class]


def figures(rows):
    """rows: per design (name, per_class). Returns the acceptance figures over them."""
    se, n, passable, within, se_passable = 0.0, 0, 0, 0, 0.0
    d50_n = d50_ok = ep_n = ep_ok = 0
    for _, per_class in rows:
        for c in per_class:
            e = c["predicted_percent"] - c["observed_percent"]
            se += e * e
            n += 1
            if 0.5 <= c["observed_percent"] <= 99.5:
                passable += 1
                within += abs(e) <= 3.0
                se_passable += e * e
        d, obs = partition(per_class, "observed_percent")
        _, pred = partition(per_class, "predicted_percent")
        o50, p50 = level(d, obs, 0.5), level(d, pred, 0.5)
        if o50 is not None and p50 is not None:
            d50_n += 1
            d50_ok += abs(p50 - o50) <= 0.1
        o25, o75, p25, p75 = level(d, obs, 0.25), level(d, obs, 0.75), level(d, pred, 0.25), level(d, pred, 0.75)
        if None not in (o25, o75, p25, p75) and o75 > o25:
            ep_n += 1
            ep_ok += abs((p75 - p25) - (o75 - o25)) <= 0.2 * (o75 - o25)
    return {"designs": len(rows), "class_points": n, "rmse_pp": math.sqrt(se / n) if n else float("nan"),
            "passable_points": passable,
            "rmse_passable_pp": math.sqrt(se_passable / passable) if passable else float("nan"), "within_3pp": within, "d50_designs": d50_n, "d50_within_0p1mm": d50_ok,
            "ep_designs": ep_n, "ep_within_20pct": ep_ok}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fit")
    ap.add_argument("--groups", nargs="*", default=[], help="NAME=PREFIX,PREFIX: designs by name prefix")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    fit = json.load(open(a.fit))
    loo = fit.get("leave_one_out") or []
    if not loo:
        sys.exit(f"{a.fit}: no leave_one_out (fit without --no-leave-one-out)")
    rows = [(r["design"], r["per_class"]) for r in loo]
    out = {"model": fit.get("model"), "all": figures(rows), "groups": {}}
    # Each design belongs to the group with the longest prefix it starts with (base-c6 to a group of
    # "base-c" rather than one of "base").
    groups = [(name, prefixes.split(",")) for name, prefixes in (g.split("=", 1) for g in a.groups)]

    def group_of(design):
        best = max(((len(p), name) for name, ps in groups for p in ps if design.startswith(p)), default=None)
        return best[1] if best else None

    for name, _ in groups:
        out["groups"][name] = figures([r for r in rows if group_of(r[0]) == name])
    if a.json:
        print(json.dumps(out, indent=2))
        return
    print(f"| {out['model']} | designs | held out RMSE (pp) | on passable points | within 3 pp | d50 within 0.1 mm "
          "| Ep within 20 % |")
    print("|---|---|---|---|---|---|---|")
    for name, f in [("all", out["all"])] + list(out["groups"].items()):
        print(f"| {name} | {f['designs']} | {f['rmse_pp']:.2f} | {f['rmse_passable_pp']:.2f} | "
              f"{f['within_3pp']} of {f['passable_points']} | "
              f"{f['d50_within_0p1mm']} of {f['d50_designs']} | {f['ep_within_20pct']} of {f['ep_designs']} |")


if __name__ == "__main__":
    main()
