#!/usr/bin/env bash
# The two rate controls compared at the same rate run (bench/results/accuracy.md, "Rate control"):
# scenes/shear_lub.toml (N = 1000, full pair model) at three Iv, each run stopping at a 2 % standard error of mu
# (strain cap 20), two runs at a time on one thread each.
#  - rate mode: nominal I = 0.14 and Iv = 0.05, 0.2, 0.45, run as given;
#  - velocity mode: nominal I and Iv both divided by the ratio r = rate run / nominal measured before (0.82,
#    0.72, 0.66 at these Iv), so that the run lands near the same I_run and Iv_run with the same viscosity
#    (Iv / I = eta / (d sqrt(rho T_y)) does not depend on the rate); then once more with r from that run
#    (0.805, 0.692, 0.618), to land on the rate mode's Iv_run.
# Seed 1 (the scene's packing) runs every point; seeds 2 and 3 repeat the rate points and the matched velocity
# points, so that the seed-to-seed scatter checks the block-average error bars.
# A point whose summary.json exists is not run again. Usage: bench/rate_control/run.sh OUT_DIR [DENSUS]
set -euo pipefail
out=${1:?usage: run.sh OUT_DIR [DENSUS]}
densus=${2:-build/densus}
scene=scenes/shear_lub.toml
mkdir -p "$out"
matched=("rate 0.05 0.14" "rate 0.2 0.14" "rate 0.45 0.14"
         "velocity 0.0621 0.1741" "velocity 0.2891 0.2024" "velocity 0.7285 0.2267")
jobs=()
for spec in "${matched[@]}" "velocity 0.061 0.1707" "velocity 0.278 0.1944" "velocity 0.682 0.2121"; do
  jobs+=("$spec 1")
done
for seed in 2 3; do
  for spec in "${matched[@]}"; do jobs+=("$spec $seed"); done
done
run_one() {
  local mode=$1 iv=$2 inertial=$3 seed=$4 dir="$out/${1}_iv${2}"
  ((seed > 1)) && dir+="_s$seed"
  [[ -f $dir/summary.json ]] && return 0
  nice -n 10 "$densus" run "$scene" --out "$dir" --threads 1 --quiet --overwrite \
    --set shear.rate_control="$mode" --set fluid.viscous_number="$iv" --set shear.inertial_number="$inertial" \
    --set particles.seed="$seed" --set run.target_mu_rel_err=0.02 --set run.strain=20 > "$dir.log" 2>&1 ||
    echo "failed: $dir (see $dir.log)"
}
# shellcheck source=bench/pool.sh
source "$(dirname "$0")/../pool.sh"
for j in "${jobs[@]}"; do
  # shellcheck disable=SC2086
  read -r mode iv inertial seed <<<"$j"
  dir="$out/${mode}_iv${iv}"
  ((seed > 1)) && dir+="_s$seed"
  [[ -f $dir/summary.json ]] && continue
  # shellcheck disable=SC2086
  pool_add run_one $j
done
wait
