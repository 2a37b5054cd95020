#!/usr/bin/env python3
"""How a model's held-out error falls with the number of designs it is fitted to (docs/study-operating-space.md,
"Is the gap the model's or the designs'?"): for each size k, `--repeats` random sets of k designs are drawn
from the POOL and held out together; the model is fitted (`sift fit --no-leave-one-out`) to the rest of the
pool and to every FIXED summary, and predicts each held-out design from the case its summary carries
(`sift predict FIT CASE --json`). Prints, per k, the held-out RMSE of % passing over every class point and
over the passable ones (observed between 0.5 and 99.5 %), the share of passable points within 3 points, and
each repeat's figures, as Markdown (or one JSON document with --json).

A curve that still falls at the pool's full size (k = 1) says more designs would lower the held-out
error; one that is flat says the model's form, not the designs' density, sets it.

Usage: scripts/learning_curve.py --sift BIN --model NAME --fixed S.json... --pool S.json... --holdout K...
       [--repeats R] [--seed N] [--jobs J] [--fit-args "..."] [--work DIR] [--json]
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor


def observed(summary):
    return [(c["diameter_mm"], c["percent_passing"]) for c in summary["classes"]]


def predicted(sift, fit, case_toml, work):
    with tempfile.NamedTemporaryFile("w", suffix=".toml", dir=work, delete=False) as f:
        f.write(case_toml)
        case = f.name
    try:
        out = subprocess.run([sift, "predict", fit, case, "--json"], check=True, capture_output=True, text=True)
    finally:
        os.unlink(case)
    return {round(c["diameter_mm"], 6): c["percent_passing"] for c in json.loads(out.stdout)["classes"]}


def one_split(args, split_id, held, training):
    fit = os.path.join(args.work, f"fit-{split_id}.json")
    cmd = [args.sift, "fit", *training, "--model", args.model, "--no-leave-one-out", "-o", fit, *args.fit_args.split()]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    errors = []  # (error in pp, passable)
    for path in held:
        summary = json.load(open(path))
        pred = predicted(args.sift, fit, summary["case_toml"], args.work)
        for d, obs in observed(summary):
            e = pred[round(d, 6)] - obs
            errors.append((e, 0.5 <= obs <= 99.5))
    return errors


def figures(errors):
    allsq = [e * e for e, _ in errors]
    pas = [e for e, p in errors if p]
    return {"points": len(errors), "rmse_pp": math.sqrt(sum(allsq) / len(allsq)),
            "passable_points": len(pas), "rmse_passable_pp": math.sqrt(sum(e * e for e in pas) / len(pas)) if pas else math.nan,
            "within_3pp": sum(abs(e) <= 3.0 for e in pas)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sift", default="build/apps/sift/sift")
    ap.add_argument("--model", required=True)
    ap.add_argument("--fixed", nargs="*", default=[], help="summaries always fitted to")
    ap.add_argument("--pool", nargs="+", required=True, help="summaries drawn from and held out")
    ap.add_argument("--holdout", nargs="+", type=int, required=True, help="designs held out together (k)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--fit-args", default="--model-error", help="more arguments to sift fit")
    ap.add_argument("--work", default=None, help="folder for the fits (default: a temporary one)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    for k in args.holdout:
        if not 1 <= k < len(args.pool):
            sys.exit(f"--holdout: {k} is outside 1..{len(args.pool) - 1} (the pool holds {len(args.pool)} designs)")
    args.work = args.work or tempfile.mkdtemp(prefix="learning-curve-")
    os.makedirs(args.work, exist_ok=True)
    rng = random.Random(args.seed)
    splits = []
    for k in args.holdout:
        for r in range(args.repeats):
            held = sorted(rng.sample(args.pool, k))
            training = args.fixed + [p for p in args.pool if p not in held]
            splits.append((k, r, held, training))
    with ThreadPoolExecutor(max_workers=args.jobs) as ex:
        results = list(ex.map(lambda s: one_split(args, f"k{s[0]}-r{s[1]}", s[2], s[3]), splits))
    out = {"model": args.model, "pool": len(args.pool), "fixed": len(args.fixed), "sizes": []}
    for k in args.holdout:
        runs = [(s, e) for s, e in zip(splits, results) if s[0] == k]
        pooled = [x for _, e in runs for x in e]
        out["sizes"].append({"held_out": k, "fitted_pool_designs": len(args.pool) - k, **figures(pooled),
                             "repeats": [{"held": [os.path.basename(p) for p in s[2]], **figures(e)} for s, e in runs]})
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"| designs of the pool fitted (of {len(args.pool)}; {len(args.fixed)} more always) | held out together | "
          "RMSE, all points (pp) | passable (pp) | passable within 3 pp | repeats' RMSE, all points |")
    print("|---|---|---|---|---|---|")
    for s in out["sizes"]:
        reps = ", ".join(f"{r['rmse_pp']:.1f}" for r in s["repeats"])
        print(f"| {s['fitted_pool_designs']} | {s['held_out']} | {s['rmse_pp']:.2f} | {s['rmse_passable_pp']:.2f} | "
              f"{s['within_3pp']} of {s['passable_points']} ({100 * s['within_3pp'] / max(1, s['passable_points']):.0f} %) | {reps} |")


if __name__ == "__main__":
    main()
