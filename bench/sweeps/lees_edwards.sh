#!/usr/bin/env bash
# The Lees-Edwards cell against the plate cell, N = 1000, I = 0.14 (nominal), the full pair
# model on triangulation edges at Iv = 0.2 and 0.02, and dry: one LE packing (scenes/shear_le.toml,
# prepared once), the plate packing of bench/sweeps/ablation.sh (OUT_PLATE/pack, prepared there), strain 6,
# window 2-6, 1 thread per run, 2 at a time, niced. The lubricated plate rows are the ablation's `ref`
# runs (OUT_PLATE/ref_iv*); the dry plate run is made here. Then the table:
#   bench/sweeps/lees_edwards.sh [OUT] [OUT_PLATE]
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-out/le}
plate=${2:-out/ablation}
bin=${DENSUS:-build/densus}
mkdir -p "$out"
[ -f "$plate/pack/run.h5" ] || bench/sweeps/ablation.sh "$plate" 2 ref
[ -f "$out/pack/run.h5" ] || nice -n 10 "$bin" run scenes/shear_le.toml --threads 1 --quiet --set run.steps=1 --out "$out/pack"
common=(--threads 1 --quiet --set prepare.enabled=false --set run.strain=6 --set run.average_from_strain=2)
le() { nice -n 10 "$bin" run scenes/shear_le.toml "${common[@]}" --set particles.file="$out/pack/run.h5" "$@"; }
le --set fluid.viscous_number=0.2 --out "$out/le_iv0.2" &
le --set fluid.viscous_number=0.02 --out "$out/le_iv0.02" &
wait
le --set fluid.viscosity=0 --out "$out/le_dry" &
nice -n 10 "$bin" run scenes/shear_lub.toml "${common[@]}" --set particles.file="$plate/pack/run.h5" \
  --set fluid.viscosity=0 --out "$out/plate_dry" &
wait
/usr/bin/python3 bench/sweeps/lees_edwards.py "plate=$plate/ref_iv0.2" "LE=$out/le_iv0.2" "plate=$plate/ref_iv0.02" \
  "LE=$out/le_iv0.02" "plate dry=$out/plate_dry" "LE dry=$out/le_dry"
