#!/bin/sh
# The coupled step's cost against N and threads, old binary against new in one run: wall time per step of
# STEPS shear steps of scenes/shear_pfv.toml from a packing (less a 1-step run: set-up and the first network
# build out), on 1 thread without lag and on 2 threads with fluid.rebuild_lag LAG, REPS interleaved
# repetitions; each line also gives the run's network builds and the summary's flow clocks (seconds).
#   bench/peers/pfv_scaling.sh PACK.h5 STEPS LAG REPS NEW_BINARY [OLD_BINARY]
# Packings: OUT/runs/pack/pfv/run.h5 of `tools/sweep grid pfv_transient` (N = 1000), the same scene prepared with
# particles.count = 8000, and the N = 1000 packing tiled 3 x 3 x 3 (bench/peers/tile_packing.py, N = 27 000).
# Run on an idle machine.
set -eu
pack=${1:?usage: pfv_scaling.sh PACK.h5 STEPS LAG REPS NEW [OLD]}
steps=$2
lag=$3
reps=$4
new=$5
old=${6:-}
root=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
one() {  # label binary threads lag
  w=""
  for n in 1 "$steps"; do
    t0=$(date +%s.%N)
    "$2" run "$root/scenes/shear_pfv.toml" --set particles.file="$pack" --set prepare.enabled=false \
      --set run.steps="$n" --set fluid.rebuild_lag="$4" --threads "$3" --quiet --overwrite --out "$tmp/$1-$n" \
      > /dev/null 2>&1
    t1=$(date +%s.%N)
    w="$w $(echo "$t1 - $t0" | bc)"
  done
  /usr/bin/python3 - "$1" "$steps" "$tmp/$1-$steps/summary.json" $w <<'PY'
import json, sys
label, steps, summary, w1, wn = sys.argv[1:]
d = json.load(open(summary))
ms = 1e3 * (float(wn) - float(w1)) / (int(steps) - 1)
print(f"{label:18s} {ms:8.3f} ms/step  builds {d['flow_builds']:3d}  factorisation {d['time_flow_factorisation']:.2f}"
      f"  triangulation {d['time_flow_triangulation']:.2f}  network {d['time_flow_network']:.2f}"
      f"  solve {d['time_flow_solve']:.2f}  wait {d['time_flow_wait']:.2f}")
PY
}
for r in $(seq "$reps"); do
  for b in new old; do
    bin=$new
    [ "$b" = old ] && bin=$old
    [ -n "$bin" ] || continue
    one "${b}_t2_lag$lag" "$bin" 2 "$lag"
    one "${b}_t1_lag0" "$bin" 1 0
  done
done
rm -rf "$tmp"
