#!/bin/sh
# Terzaghi 1D consolidation of a saturated packing (docs/pore_flow.md section 7), bench/sweeps/terzaghi.toml:
#  1. the confined packing (PACK.h5, e.g. OUT/pack/run.h5 of pfv_transient.sh) at rest, equilibrated dry at
#     its confining stress (750 Pa, no shear, no glue) for 1500 steps (OUT/eq);
#  2. dry: the top plate's load stepped to 1500 Pa (restart of OUT/eq): the settlement gives M (OUT/dry);
#  3. the network permeability k of the equilibrated packing under an imposed pressure drop
#     (build/densus_permeability) and of the consolidated one;
#  4. saturated: the same step with the DEM-PFV coupling, viscosity ETA, drained at the top (OUT/wet);
#  5. bench/sweeps/terzaghi.py: settlement and base pore pressure against Terzaghi's series, the figure.
# Usage: bench/sweeps/terzaghi.sh OUT PACK.h5 [ETA] [STEPS]   (ETA in Pa s; STEPS after the load step)
set -eu
out=${1:?usage: terzaghi.sh OUT PACK.h5 [ETA] [STEPS]}
pack=${2:?usage: terzaghi.sh OUT PACK.h5 [ETA] [STEPS]}
eta=${3:-2.5}
steps=${4:-16000}
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=$root/build/densus
scene=$root/bench/sweeps/terzaghi.toml
mkdir -p "$out"
# The packing at rest (the confined packing's frame carries the affine start-up profile of the shear).
cp "$pack" "$out/pack0.h5"
/usr/bin/python3 - "$out/pack0.h5" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    for k in ("velocity", "angular_velocity"):
        f["particles/grains/" + k + "/value"][...] = 0
PY
run() { nice -n 10 "$bin" run "$@" --threads 1 --quiet; }
run "$scene" --set particles.file="$out/pack0.h5" --set prepare.enabled=false --set fluid.coupling=false \
  --set shear.normal_stress=750 --set run.steps=1500 --set run.snapshot_interval=1500 --out "$out/eq"
total=$((1500 + steps))
run --restart "$out/eq/run.h5" --set shear.normal_stress=1500 --set run.steps=4500 --out "$out/dry" &
run --restart "$out/eq/run.h5" --set shear.normal_stress=1500 --set fluid.coupling=true \
  --set fluid.viscosity="$eta" --set run.steps="$total" --out "$out/wet" &
wait
for state in eq wet; do
  nice -n 10 "$root/build/densus_permeability" "$scene" particles.file="$out/$state/run.h5" prepare.enabled=false \
    fluid.viscosity="$eta" > "$out/k_$state.txt"
done
/usr/bin/python3 "$root/bench/sweeps/terzaghi.py" "$out" "$root/bench/figures/terzaghi.png" | tee "$out/report.txt"
