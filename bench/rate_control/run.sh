#!/usr/bin/env bash
# The two rate controls compared at the same rate run (bench/results/accuracy.md, "Rate control"):
# scenes/shear_lub.toml (N = 1000, full pair model) at three Iv, each run stopping at a 2 % standard error of mu
# (strain cap 20), two runs at a time on one thread each.
#  - rate mode: nominal I = 0.14 and Iv = 0.05, 0.2, 0.45, run as given;
#  - velocity mode: nominal I and Iv both divided by the ratio r = rate run / nominal measured before (0.82,
#    0.72, 0.66 at these Iv), so that the run lands near the same I_run and Iv_run with the same viscosity
#    (Iv / I = eta / (d sqrt(rho T_y)) does not depend on the rate); then once more with r from that run
#    (0.805, 0.692, 0.618), to land on the rate mode's Iv_run.
# Usage: bench/rate_control/run.sh OUT_DIR [DENSUS]
set -euo pipefail
out=${1:?usage: run.sh OUT_DIR [DENSUS]}
densus=${2:-build/densus}
scene=scenes/shear_lub.toml
mkdir -p "$out"
jobs=()
for spec in "rate 0.05 0.14" "rate 0.2 0.14" "rate 0.45 0.14" \
            "velocity 0.061 0.1707" "velocity 0.278 0.1944" "velocity 0.682 0.2121" \
            "velocity 0.0621 0.1741" "velocity 0.2891 0.2024" "velocity 0.7285 0.2267"; do
  read -r mode iv inertial <<<"$spec"
  jobs+=("$mode $iv $inertial")
done
run_one() {
  local mode=$1 iv=$2 inertial=$3 dir="$out/${1}_iv${2}"
  [[ -f $dir/summary.json ]] && return 0
  nice -n 10 "$densus" run "$scene" --out "$dir" --threads 1 --quiet \
    --set shear.rate_control="$mode" --set fluid.viscous_number="$iv" --set shear.inertial_number="$inertial" \
    --set run.target_mu_rel_err=0.02 --set run.strain=20 > "$dir.log" 2>&1 || echo "failed: $dir (see $dir.log)"
}
i=0
for j in "${jobs[@]}"; do
  run_one $j &
  i=$((i + 1))
  ((i % 2 == 0)) && wait
done
wait
