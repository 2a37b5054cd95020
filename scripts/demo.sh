#!/usr/bin/env bash
# The whole idea of sift on a fresh machine, in a few minutes on two cores:
#   1. DEM of three small screens (square apertures, slots along and across the flow),
#   2. their microscopic attempt statistics and passings,
#   3. a process model calibrated to the three runs,
#   4. a prediction for a design that was never simulated,
#   5. an HTML report comparing designs and model.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
scripts/setup.sh
build=${SIFT_BUILD_DIR:-build}
out=${SIFT_DEMO_DIR:-out/demo}
step() { printf '\n== %s\n' "$*"; }

step "building sift (Release) in $build/"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" -j "$(nproc)" --target sift
sift="$build/apps/sift/sift"
mkdir -p "$out"

step "throughput of the DEM loop on a settled, vibrating bed (sift bench, 5,000 spheres, short)"
"$sift" bench --particles 5000 --steps 5000 --settle-s 0.05 --warm-s 0.05

for c in demo demo_ay7 demo_ax7; do
  step "simulating data/cases/$c.toml -> $out/$c.h5"
  "$sift" simulate "data/cases/$c.toml" -o "$out/$c.h5"
done

step "attempt statistics and passings of the square-aperture run"
"$sift" attempts "$out/demo.h5"

step "fitting the shape-aware Whiten & White model to the three runs"
"$sift" fit "$out/demo.h5" "$out/demo_ay7.h5" "$out/demo_ax7.h5" --model shape-constant -o "$out/fit.json"

step "predicting a design that was not simulated: slots 14 mm along the flow (data/cases/series_ay14.toml)"
"$sift" predict "$out/fit.json" data/cases/series_ay14.toml

step "comparison report"
"$sift" report "$out/demo.h5" "$out/demo_ay7.h5" "$out/demo_ax7.h5" --fit "$out/fit.json" \
  -o "$out/report.html" --csv "$out/report-data"

printf '\nThe report is %s/report.html (open it in a browser); run files, fit and plotted data are in %s/.\n' \
  "$out" "$out"
