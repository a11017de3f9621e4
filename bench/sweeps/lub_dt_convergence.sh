#!/usr/bin/env bash
# Time-step convergence of the lubricated shear: mu and phi_bulk against dt for the implicit
# and the explicit lubrication schemes at Iv = 0.02 and 0.2, all from one prepared packing, strain 8,
# window 2-8, 1 thread per run, JOBS runs at a time. Table: bench/sweeps/lub_dt_convergence.py OUT.
#   bench/sweeps/lub_dt_convergence.sh [OUT] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-out/lub_dt}
jobs=${2:-2}
bin=${DENSUS:-build/densus}
mkdir -p "$out"
# One packing for every run (the confinement's dt would otherwise follow time.step_factor).
[ -f "$out/pack/run.h5" ] || nice -n 10 "$bin" run scenes/shear_lub.toml --threads 1 --quiet --set run.steps=1 \
  --out "$out/pack"
pack=$(realpath "$out/pack/run.h5")
run() {  # name iv settings...
  local name=$1 iv=$2
  shift 2
  [ -f "$out/$name/summary.json" ] && grep -q '"status": "ok"' "$out/$name/summary.json" && return 0
  nice -n 10 "$bin" run scenes/shear_lub.toml --threads 1 --quiet --set particles.file="$pack" \
    --set prepare.enabled=false --set fluid.viscous_number="$iv" --set run.strain=8 \
    --set run.average_from_strain=2 "$@" --out "$out/$name" > "$out/$name.log" 2>&1
}
export -f run
export out bin pack
{
  for iv in 0.02 0.2; do
    for f in 0.2 0.1 0.05; do echo "new_iv${iv}_f$f $iv --set time.step_factor=$f"; done
    echo "old_iv${iv}_default $iv --set lubrication.integration=explicit"
    echo "old_iv${iv}_f0.1 $iv --set lubrication.integration=explicit --set time.step_factor=0.1 --set lubrication.step_factor=10"
  done
  echo "new_iv0.2_f0.025 0.2 --set time.step_factor=0.025"
  echo "old_iv0.02_f0.05 0.02 --set lubrication.integration=explicit --set time.step_factor=0.05 --set lubrication.step_factor=10"
  echo "old_iv0.2_lub0.05 0.2 --set lubrication.integration=explicit --set lubrication.step_factor=0.05"
} | xargs -P "$jobs" -L 1 bash -c 'run "$@"' _
