"""Compares two runs of one study: % passing per passable class (below 99.9 %) of each run found in both,
against the 95 % interval of a difference from the runs' own intervals, and their wall times.

Usage: scripts/compare_studies.py OLD_DIR NEW_DIR (each a `sift study` output folder). Prints Markdown.
"""
import json, math, sys
from pathlib import Path
old = Path(sys.argv[1]); new = Path(sys.argv[2])
Z=1.959963984540054
tot=0; inside=0; rows=[]; worst=(0,None)
for f in sorted((new/'summaries').glob('*.json')):
    o = old/'summaries'/f.name
    if not o.is_file(): continue
    a=json.loads(o.read_text()); b=json.loads(f.read_text())
    for ca, cb in zip(a['classes'], b['classes']):
        d=ca['diameter_mm']
        if ca['percent_passing']>=99.9 or ca['passed_count']==0: continue
        hwa=0.5*(ca['percent_passing_ci_high']-ca['percent_passing_ci_low']); hwb=0.5*(cb['percent_passing_ci_high']-cb['percent_passing_ci_low'])
        bound=math.hypot(hwa,hwb)
        delta=cb['percent_passing']-ca['percent_passing']
        tot+=1; ok=abs(delta)<=bound; inside+=ok
        if abs(delta)/bound>worst[0]: worst=(abs(delta)/bound,(f.stem,d,delta,bound))
        rows.append((f.stem,d,ca['percent_passing'],cb['percent_passing'],delta,bound,ok))
print("| run | d (mm) | t_c/50 | t_c/12.5 | difference | 95 % of a difference |")
print("|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r[0]} | {r[1]:g} | {r[2]:.2f} | {r[3]:.2f} | {r[4]:+.2f}{'' if r[6] else ' **!**'} | ±{r[5]:.2f} |")
print(f"\n{inside} of {tot} class points within the 95 % interval of a difference "
      f"(by chance about {0.95 * tot:.1f}); the largest difference in its own units: {worst[1][0]}, "
      f"{worst[1][1]:g} mm, {worst[1][2]:+.2f} pp against ±{worst[1][3]:.2f}")
wa = json.loads((old / "wall_s.json").read_text())
wb = json.loads((new / "wall_s.json").read_text())
print(f"\nWall time per run, s (old, new); sum {sum(wa.values()):.0f} against {sum(wb.values()):.0f}:\n")
for k, v in sorted(wb.items()):
    print(f"- {k}: {wa.get(k, float('nan')):.0f}, {v:.0f}")
