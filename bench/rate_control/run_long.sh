#!/usr/bin/env bash
# Is the two modes' gap at Iv = 0.05 (bench/rate_control/run.sh: phi_bulk 0.006 and mu 0.03 apart, 3 seeds)
# a start-up memory? The matched pair (rate: Iv 0.05, I 0.14; velocity: Iv 0.0621, I 0.1741) sheared to a fixed
# strain 30 (no stopping rule), averaged from strain 10, seeds 1 and 2, two runs at a time.
# Usage: bench/rate_control/run_long.sh OUT_DIR [DENSUS]
set -euo pipefail
out=${1:?usage: run_long.sh OUT_DIR [DENSUS]}
densus=${2:-build/densus}
mkdir -p "$out"
run_one() {
  local mode=$1 iv=$2 inertial=$3 seed=$4 dir="$out/${1}_iv${2}_s${4}"
  [[ -f $dir/summary.json ]] && return 0
  nice -n 10 "$densus" run scenes/shear_lub.toml --out "$dir" --threads 1 --quiet --overwrite \
    --set shear.rate_control="$mode" --set fluid.viscous_number="$iv" --set shear.inertial_number="$inertial" \
    --set particles.seed="$seed" --set run.strain=30 --set run.average_from_strain=10 > "$dir.log" 2>&1 ||
    echo "failed: $dir (see $dir.log)"
}
for seed in 1 2; do
  run_one rate 0.05 0.14 "$seed" &
  run_one velocity 0.0621 0.1741 "$seed" &
  wait
done
