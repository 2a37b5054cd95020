#!/usr/bin/env bash
# Times LIGGGHTS (the peer, on the case's own perforated deck: scripts/liggghts_screen.py) and sift on the
# SAME simulated window of one case, 1 and 2 cores, alternating the codes, each under /usr/bin/time -v.
# docs/performance.md, "The peer on the real screen (LIGGGHTS 3.8)".
#
#   bench/liggghts/time_screen.sh [--case FILE] [--from-s T0] [--window-s W] [--cores "1 2"] [--reps N]
#                                 [--out DIR] [--liggghts-restart FILE] [--force]
# OUT (default ${TMPDIR:-/tmp}/sift-time-screen-CASE) keeps the beds, logs and results; a second call reuses
# its beds at T0.
#
# Both codes start from a bed of their own at t = T0 (default the case's run.steady_from_s) and run W s
# (default 0.2 s); only that loop is timed:
#   - LIGGGHTS: the folder `liggghts_screen.py build` writes (OUT/liggghts), run untimed from t = 0 to T0 on
#     one core, then its `in.window` from that state for W s under `mpirun -np P`. Its figure: the
#     particle-steps of the run (the sum over its steps of the spheres present, from the thermo rows' atom
#     counts every 0.01 s) over the run's "Loop time". --liggghts-restart FILE takes the state at T0 from a
#     restart of a longer run of the same case instead, copied into OUT/liggghts: for the base case's
#     3.5 s (an hour of LIGGGHTS), `liggghts_screen.py run DIR --end-time 3.5` leaves DIR/restart/end.restart.
#   - sift: `sift bench --case CASE --from-s T0 --window-s W --state-file OUT/sift-state.h5 --threads P`,
#     which makes the bed at T0 once (untimed) and times the window's steps (its particle_steps_per_s).
# Each timed run is alternated (LIGGGHTS then sift, then sift then LIGGGHTS on the next repetition), one at
# a time. Peak memory is GNU time's "Maximum resident set size" (for mpirun: the largest single rank).
# Take W >= 0.1 s on the base case: sift's timed window includes its first steps after loading the state
# (~0.25 s for the first on the base bed), LIGGGHTS's setup (its first lists and forces) is outside its loop.
#
# The machine must be quiet: the script refuses to start while the 1-minute load average is above 0.5
# (--force skips that check, for a functional test only: such timings are not results), and prints the
# load before every timed run. Environment: SIFT (the sift binary; default build/apps/sift/sift of this
# tree), PYTHON (default /usr/bin/python3). Results: a Markdown table on stdout, every run's JSON in
# OUT/results.jsonl, logs beside it.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
SIFT=${SIFT:-$repo/build/apps/sift/sift}
PYTHON=${PYTHON:-/usr/bin/python3}
peer="$PYTHON $repo/scripts/liggghts_screen.py"

case_file=$repo/data/cases/demo.toml
from_s=""
window_s=0.2
cores="1 2"
reps=2
out=""
lig_restart=""
force=0
while (($#)); do
  case "$1" in
    --case) case_file=$2; shift 2 ;;
    --from-s) from_s=$2; shift 2 ;;
    --window-s) window_s=$2; shift 2 ;;
    --cores) cores=$2; shift 2 ;;
    --reps) reps=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --liggghts-restart) lig_restart=$2; shift 2 ;;
    --force) force=1; shift ;;
    -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
    *) echo "time_screen.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done

load1() { cut -d' ' -f1 /proc/loadavg; }
if ((force == 0)) && awk -v l="$(load1)" 'BEGIN { exit !(l > 0.5) }'; then
  echo "time_screen.sh: 1-minute load average $(load1) > 0.5: the machine is not quiet; not starting" >&2
  exit 3
fi
for tool in /usr/bin/time mpirun liggghts "$SIFT"; do
  command -v "$tool" > /dev/null || { echo "time_screen.sh: $tool not found (SIFT_WITH_PEERS=1 scripts/setup.sh installs LIGGGHTS; /usr/bin/time is Debian's 'time')" >&2; exit 2; }
done

case_file=$(cd "$(dirname "$case_file")" && pwd)/$(basename "$case_file")
# The case's steady_from_s as T0 unless given; the step counts follow from the LIGGGHTS build's time step.
if [[ -z "$from_s" ]]; then
  from_s=$("$PYTHON" -c 'import sys, tomllib; print(tomllib.load(open(sys.argv[1], "rb")).get("run", {}).get("steady_from_s", 0.0))' "$case_file")
fi
name=$(basename "$case_file" .toml)
out=${out:-${TMPDIR:-/tmp}/sift-time-screen-$name}  # outside the tree by default
mkdir -p "$out"
out=$(cd "$out" && pwd)
# The beds kept in OUT are those at one T0 of one case: another call must ask for the same
key="$case_file $from_s"
if [[ -s "$out/bed.key" && "$(cat "$out/bed.key")" != "$key" ]]; then
  echo "time_screen.sh: $out holds the beds of '$(cat "$out/bed.key")', not '$key': give another --out" >&2
  exit 2
fi
echo "$key" > "$out/bed.key"
results=$out/results.jsonl  # this call's runs (an earlier call's are replaced)
: > "$results"

awk -v t="$from_s" -v w="$window_s" 'BEGIN { exit !(t > 0 && w > 0) }' ||
  { echo "time_screen.sh: --from-s $from_s and --window-s $window_s must be > 0" >&2; exit 2; }
end_s=$("$PYTHON" -c "print('%.6g' % ($from_s + $window_s))")
[[ -z "$lig_restart" || -s "$lig_restart" ]] || { echo "time_screen.sh: no restart $lig_restart" >&2; exit 2; }

# ---- LIGGGHTS: the folder and its state at T0 (untimed) ----
# The timed runs read restart/t0.restart of OUT/liggghts and run in.window for nwin steps; they write their
# outflow records there too (named by the restart's step), never into the folder a given restart came from.
lig=$out/liggghts
t0_restart=$lig/restart/t0.restart
if [[ ! -s "$t0_restart" ]]; then
  $peer build "$case_file" -o "$lig" --end-time "$from_s" --checkpoint-every-s "$from_s" 2> "$out/build.log"
  if [[ -n "$lig_restart" ]]; then
    cp "$lig_restart" "$t0_restart"
  else
    echo "time_screen.sh: LIGGGHTS bed of $name up to t = $from_s s (untimed, one core) in $lig" >&2
    $peer run "$lig" --np 1 2>> "$out/build.log"
    [[ -s "$lig/restart/end.restart" ]] || { echo "time_screen.sh: no bed at T0 (see $lig/screen.0.out)" >&2; exit 1; }
    cp "$lig/restart/end.restart" "$t0_restart"
  fi
fi
dt=$("$PYTHON" -c 'import json, sys; print(json.load(open(sys.argv[1]))["time_step_s"])' "$lig/screen.json")
nwin=$("$PYTHON" -c "print(max(1, round($window_s / $dt)))")

# ---- sift: its state file at T0 (the first bench makes it, untimed, and is not counted) ----
state=$out/sift-state.h5
if [[ ! -s "$state" ]]; then
  echo "time_screen.sh: sift bed of $name up to t = $from_s s (untimed, one thread)" >&2
  "$SIFT" bench --case "$case_file" --from-s "$from_s" --window-s "$window_s" --state-file "$state" --threads 1 \
    --json > "$out/sift-prepare.json"
fi

peak_mb() { awk -F: '/Maximum resident set size/ { printf "%.1f", $2 / 1024 }' "$1"; }

run_liggghts() {  # P REP
  local p=$1 rep=$2 tag="liggghts-np$1-rep$2"
  local load; load=$(load1)
  (cd "$lig" && /usr/bin/time -v -o "$out/$tag.time" mpirun --allow-run-as-root -np "$p" liggghts -in in.window \
     -var restart restart/t0.restart -var nwin "$nwin" -var final /dev/null -log "$out/$tag.log" > "$out/$tag.out" 2>&1)
  local rate; rate=$($peer loop-rate "$out/$tag.log")
  "$PYTHON" - "$rate" "$p" "$rep" "$load" "$(peak_mb "$out/$tag.time")" >> "$results" <<'EOF'
import json, sys
r = json.loads(sys.argv[1])
print(json.dumps({"code": "LIGGGHTS", "cores": int(sys.argv[2]), "rep": int(sys.argv[3]), "load_before": float(sys.argv[4]),
                  "loop_s": r["loop_time_s"], "steps": r["steps"], "mean_particles": r["mean_particles"],
                  "particle_steps_per_s": r["particle_steps_per_s"], "peak_rss_mb": float(sys.argv[5] or "nan")}))
EOF
}

run_sift() {  # P REP
  local p=$1 rep=$2 tag="sift-t$1-rep$2"
  local load; load=$(load1)
  /usr/bin/time -v -o "$out/$tag.time" "$SIFT" bench --case "$case_file" --from-s "$from_s" --window-s "$window_s" \
    --state-file "$state" --threads "$p" --json > "$out/$tag.json" 2> "$out/$tag.err"
  "$PYTHON" - "$out/$tag.json" "$p" "$rep" "$load" "$(peak_mb "$out/$tag.time")" >> "$results" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
print(json.dumps({"code": "sift", "cores": int(sys.argv[2]), "rep": int(sys.argv[3]), "load_before": float(sys.argv[4]),
                  "loop_s": r["wall_time_s"], "steps": r["steps"], "mean_particles": r["particles"],
                  "particle_steps_per_s": r["particle_steps_per_s"], "peak_rss_mb": float(sys.argv[5] or "nan")}))
EOF
}

echo "time_screen.sh: $name, window t = $from_s .. $end_s s, cores: $cores, $reps repetitions, alternating" >&2
for ((rep = 1; rep <= reps; rep++)); do
  for p in $cores; do
    if ((rep % 2 == 1)); then run_liggghts "$p" "$rep"; run_sift "$p" "$rep"
    else run_sift "$p" "$rep"; run_liggghts "$p" "$rep"; fi
    tail -n 2 "$results" | sed 's/^/  /' >&2
  done
done

"$PYTHON" - "$results" "$name" "$from_s" "$end_s" <<'EOF'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print(f"### {sys.argv[2]}: window t = {sys.argv[3]} .. {sys.argv[4]} s\n")
print("| code | cores | rep | loop (s) | steps | mean particles | particle-steps/s | peak RSS (MB) | load before |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['code']} | {r['cores']} | {r['rep']} | {r['loop_s']:.2f} | {r['steps']} | {r['mean_particles']:.0f} | "
          f"{r['particle_steps_per_s']:.3g} | {r['peak_rss_mb']:.1f} | {r['load_before']:.2f} |")
print("\n| cores | sift median | LIGGGHTS median | sift / LIGGGHTS |")
print("|---|---|---|---|")
for p in sorted({r["cores"] for r in rows}):
    s = [r["particle_steps_per_s"] for r in rows if r["cores"] == p and r["code"] == "sift"]
    g = [r["particle_steps_per_s"] for r in rows if r["cores"] == p and r["code"] == "LIGGGHTS"]
    if s and g:
        print(f"| {p} | {statistics.median(s):.3g} | {statistics.median(g):.3g} | {statistics.median(s) / statistics.median(g):.2f} |")
EOF
