#!/usr/bin/env bash
# The viscous limit (bench/results/accuracy.md, "Viscous limit"): scenes/shear_lub.toml (N = 1000, full pair
# model) in rate mode, so that the Iv and I asked are the ones run, at Iv = 0.02, 0.2, 0.45 and I = 0.14, 0.05,
# 0.02 (Stokes number St = I^2 / Iv from 1 to 1e-3). Each run prepares its own packing (seed 1: the same
# confined packing for every point, about 3 s) and stops at a 2 % standard error of mu (strain cap 12).
# The steps per unit strain grow as 1/I at the contact time step (about 2 100 at I = 0.14, 14 800 at 0.02),
# so the I = 0.02 points go first. Particle frames every 5 000 steps for the contact-shell solid fraction
# (bench/viscous_limit/table.py).
# Extra points: "IV I KEY=VALUE ..." lines in the file named by EXTRA (one run each, named after the keys).
# A point whose summary.json exists is not run again. Two runs at a time, one thread each.
# Usage: bench/viscous_limit/run.sh OUT_DIR [DENSUS]
set -euo pipefail
out=${1:?usage: run.sh OUT_DIR [DENSUS]}
densus=${2:-build/densus}
scene=scenes/shear_lub.toml
cap=${CAP:-12}
mkdir -p "$out"
jobs=()
for inertial in 0.02 0.05 0.14; do
  for iv in 0.45 0.2 0.02; do jobs+=("$iv $inertial"); done
done
if [[ -n ${EXTRA:-} ]]; then
  while read -r line; do [[ -n $line && $line != \#* ]] && jobs+=("$line"); done <"$EXTRA"
fi
name_of() {  # iv I [key=value ...] -> directory name
  local n="iv$1_I$2"
  shift 2
  local key
  for kv in "$@"; do  # contact.roughness=0.07 -> _roughness0.07
    key=${kv%%=*}
    n+="_${key##*.}${kv#*=}"
  done
  echo "$n"
}
run_one() {
  local iv=$1 inertial=$2
  shift 2
  local dir sets=()
  dir="$out/$(name_of "$iv" "$inertial" "$@")"
  for kv in "$@"; do sets+=(--set "$kv"); done
  nice -n 10 "$densus" run "$scene" --out "$dir" --threads 1 --quiet --overwrite \
    --set shear.rate_control=rate --set fluid.viscous_number="$iv" --set shear.inertial_number="$inertial" \
    --set run.target_mu_rel_err=0.02 --set run.strain="$cap" --set run.snapshot_interval=5000 \
    "${sets[@]}" >"$dir.log" 2>&1 || echo "failed: $dir (see $dir.log)"
}
# shellcheck source=bench/pool.sh
source "$(dirname "$0")/../pool.sh"
for j in "${jobs[@]}"; do
  # shellcheck disable=SC2086
  set -- $j
  [[ -f $out/$(name_of "$@")/summary.json ]] && continue
  pool_add run_one "$@"
done
wait
