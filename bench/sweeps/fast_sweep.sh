#!/usr/bin/env bash
# The 8-point mu(Iv) sweep in minutes: two chains of continuation run side by side, one
# thread each; every point after a chain's first starts from the last frame (positions, velocities, plate
# gap) of its neighbour's run instead of the confined packing, so its transient is that of a change of Iv
# by 2x, not the dilation from rest; each run stops itself with the stopping rule (run.target_mu_rel_err,
# MSER-5 transient + batch means, ecs/steady_state.hpp) or at the strain cap. Table and the check against
# the earlier sweep's values: bench/sweeps/fast_sweep.py OUT.
#   bench/sweeps/fast_sweep.sh OUT PACK [TARGET] [CAP]
# PACK: a confined packing of scenes/shear_lub.toml (a run.h5; e.g. `densus run scenes/shear_lub.toml
# --set run.steps=1 --out P` makes P/run.h5). TARGET: relative standard error of mu (default 0.0102), CAP:
# strain cap of every run (default 20).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:?OUT}
pack=$(realpath "${2:?PACK}")
target=${3:-0.0102}  # 1.96 x 0.0102 = 2 %: every point's 95 % interval within +-2 % of its mean
cap=${4:-20}
bin=${DENSUS:-build/densus}
mkdir -p "$out"
# The plate gap of a run.h5's last frame (the one particles.file reads).
gap() {
  PYTHONPATH=tools/python /usr/bin/python3 -c \
    "import sys; from densus_analysis import Run; print(repr(float(Run(sys.argv[1]).frame(-1).box[1])))" "$1"
}
# The plates move at V = gammadot H_0 from the start of the shear on (H_0 the gap then; bench/RESULTS.md "The Iv
# actually run"): a point continued from a dilated state (gap H) gets shear.shear_rate = gammadot H_0 / H and the
# viscosity of its Iv at gammadot, so its plates, viscosity and stress are those of a run from the packing.
h0=$(gap "$pack")
chain() {  # Iv values in order; the first starts from the packing (affine profile), the others continue
  local prev=$pack first=true gd=
  for iv in "$@"; do
    local dir=$out/iv$iv
    local rate=()
    if [ $first = false ]; then
      rate=(--set fluid.viscosity="$(/usr/bin/python3 -c "print(repr($iv * 750.0 / $gd))")"
        --set shear.shear_rate="$(/usr/bin/python3 -c "print(repr($gd * $h0 / $(gap "$prev")))")")
    else
      rate=(--set fluid.viscous_number="$iv")
    fi
    if ! { [ -f "$dir/summary.json" ] && grep -q '"status": "ok"' "$dir/summary.json"; }; then
      # observe_interval 50: the rule's 20 batches of >= 5 rows then need 100 rows x 50 steps = 2.1 strain, not 4.1
      # (the interval is observation only); without a detected transient the window is from strain 2
      # (first run) or 1 (continued run)
      nice -n 10 "$bin" run scenes/shear_lub.toml --threads 1 --quiet --set particles.file="$prev" \
        --set prepare.enabled=false "${rate[@]}" --set shear.initial_profile=$first --set run.strain="$cap" \
        --set run.target_mu_rel_err="$target" --set run.observe_interval=50 \
        --set run.average_from_strain=$([ $first = true ] && echo 2 || echo 1) --out "$dir" > "$dir.log" 2>&1
    fi
    # the scene's shear rate (I = 0.14), full precision, from the chain's first run
    [ -n "$gd" ] || gd=$(/usr/bin/python3 -c "import json, sys; print(repr(json.load(open(sys.argv[1]))['shear_rate']))" "$dir/summary.json")
    prev=$(realpath "$dir/run.h5")
    first=false
  done
}
start=$(date +%s)
# low and high Iv as two chains (about the same CPU: the low-Iv points run longer, the high-Iv steps cost more)
chain 0.005 0.01 0.02 0.05 &
a=$!
chain 0.1 0.2 0.3 0.45 &
b=$!
wait $a $b
echo "wall $(($(date +%s) - start)) s" | tee "$out/wall.txt"
