#!/usr/bin/env bash
# Ablation of the full pair model at Iv = 0.02 and 0.2: one change at a time against
# the reference (scenes/shear_lub.toml, I = 0.14), every N = 1000 run from one prepared packing, strain 6,
# window 2-6 (10 blocks), /pairs every 2000 steps (the glued-layer split), 1 thread per run, JOBS at a
# time, niced. Table and figure: /usr/bin/python3 bench/sweeps/ablation.py OUT.
#   bench/sweeps/ablation.sh [OUT] [JOBS] [ROW...]     (ROW: run only these rows, e.g. ref stiff)
# Several instances may share OUT (a run in progress elsewhere is skipped; a finished one too).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-out/ablation}
jobs=${2:-2}
shift $(( $# > 2 ? 2 : $# ))
only=" $* "
bin=${DENSUS:-build/densus}
mkdir -p "$out"
# One packing per N (the confinement's dt would otherwise follow time.step_factor and the stiffness).
pack() {  # N
  local d="$out/pack$([ "$1" = 1000 ] || echo "$1")"
  [ -f "$d/run.h5" ] || nice -n 10 "$bin" run scenes/shear_lub.toml --threads 1 --quiet --set run.steps=1 \
    --set particles.count="$1" --out "$d" > "$d.log" 2>&1
  realpath "$d/run.h5"
}
run() {  # name iv pack settings...
  local name=$1 iv=$2 pk=$3
  shift 3
  # one job per run even with several instances of this script sharing OUT (each job is its own bash)
  exec 9> "$out/$name.lock"
  flock -n 9 || return 0
  # "@N": a packing of N spheres, prepared by the first run that needs it (inside its job slot).
  if [[ "$pk" == @* ]]; then pk=$(flock "$out/pack${pk#@}.lock" bash -c 'pack "$1"' _ "${pk#@}"); fi
  [ -f "$out/$name/summary.json" ] && grep -q '"status": "ok"' "$out/$name/summary.json" && return 0
  nice -n 10 "$bin" run scenes/shear_lub.toml --threads 1 --quiet --set particles.file="$pk" \
    --set prepare.enabled=false --set fluid.viscous_number="$iv" --set run.strain=6 \
    --set run.average_from_strain=2 --set output.pairs_interval=2000 "$@" --out "$out/$name" > "$out/$name.log" 2>&1
}
export -f run pack
export out bin
p1=$(pack 1000)
rows() {  # the rows in priority order: name settings...
  echo "ref"
  echo "stiff --set contact.stiffness_over_radius=2.25e6 --set output.pairs_interval=4000"
  echo "rough_half --set contact.roughness=0.0175"
  echo "rough_double --set contact.roughness=0.07"
  echo "cutoff1.5 --set lubrication.pairs=cutoff --set lubrication.cutoff=1.5"
  echo "rolling1.5 --set lubrication.rolling_prefactor=1.5"
  echo "floor0.1 --set lubrication.gap_floor=0.1"
  echo "shift --set lubrication.regularisation=shift"
  echo "N4000 @4000"
  echo "dt_quarter --set time.step_factor=0.05 --set output.pairs_interval=8000"
  echo "maxwell_off --set lubrication.viscoelastic=false"
}
rows | while read -r name rest; do
  [ "$only" = "  " ] || [[ "$only" == *" $name "* ]] || continue
  pk=$p1
  if [[ "$rest" == @* ]]; then pk=$rest; rest=""; fi
  # no trailing blank: xargs -L would join the next line
  for iv in 0.02 0.2; do echo "${name}_iv$iv $iv $pk${rest:+ $rest}"; done
done | xargs -P "$jobs" -L 1 bash -c 'run "$@"' _
