#!/bin/sh
# Network rebuild criterion: the same coupled transient (scenes/shear_pfv.toml from the confined packing
# PACK.h5, to STRAIN) under fluid.rebuild = "displacement" (the pair list's Verlet bound, every pair-list
# rebuild re-triangulates) and "edges" (the network kept until a pore edge changed by 2 x
# lubrication.rebuild_displacement mean radii) at the tolerances TOLS; then bench/peers/pfv_rebuild.py
# compares peak T_x/T_y, pore pressure, phi and builds per unit strain. Two runs at a time, 1 thread each.
#   bench/peers/pfv_rebuild.sh PACK.h5 OUT [STRAIN] [TOLS]
set -eu
pack=${1:?usage: pfv_rebuild.sh PACK.h5 OUT [STRAIN] [TOLS]}
out=${2:?usage}
strain=${3:-1.5}
tols=${4:-0.2 0.4}
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${DENSUS:-$root/build/densus}
mkdir -p "$out"
run() {  # name, then --set options
  name=$1
  shift
  opts=""
  for kv in "$@"; do opts="$opts --set $kv"; done
  /usr/bin/time -f "%U %S" -o "$out/$name.cpu" nice -n 10 "$bin" run "$root/scenes/shear_pfv.toml" \
    --set particles.file="$pack" --set prepare.enabled=false --set run.strain="$strain" \
    --set run.average_from_strain="$(/usr/bin/python3 -c "print($strain / 2)")" --threads 1 --quiet $opts \
    --out "$out/$name" > "$out/$name.log" 2>&1
}
run displacement fluid.rebuild=displacement &
for t in $tols; do
  run "edges_$t" fluid.rebuild=edges lubrication.rebuild_displacement="$t" &
  wait -n 2>/dev/null || wait
done
wait
/usr/bin/python3 "$root/bench/peers/pfv_rebuild.py" "$out" displacement $(for t in $tols; do printf 'edges_%s ' "$t"; done)
