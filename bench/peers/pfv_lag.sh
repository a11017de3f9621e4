#!/bin/sh
# What a lagged (background) network build costs in accuracy: the coupled transient of scenes/shear_pfv.toml
# from the confined packing PACK.h5 to STRAIN under several rebuild settings, against a reference whose
# network is rebuilt at least every 10 steps (fluid.rebuild = "displacement", lubrication.rebuild_interval =
# 10); bench/peers/pfv_rebuild.py prints the RMS differences of the T_x/T_y and pore-pressure curves against
# it. "floor" repeats the reference with the particles kept in id order (neighbours.reorder = false): the
# same model to round-off, so its RMS difference is the chaotic floor below which no setting can be judged.
# Lagged builds are run from the predicted positions (fluid.rebuild_predict, the default) and from the
# current ones ("_now").
#   bench/peers/pfv_lag.sh PACK.h5 OUT [STRAIN]
# Two runs at a time, 1 thread each.
set -eu
pack=${1:?usage: pfv_lag.sh PACK.h5 OUT [STRAIN]}
out=${2:?usage}
strain=${3:-1.5}
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${DENSUS:-$root/build/densus}
mkdir -p "$out"
run() {  # name, then key=value settings
  name=$1
  shift
  opts=""
  for kv in "$@"; do opts="$opts --set $kv"; done
  /usr/bin/time -f "%U %S" -o "$out/$name.cpu" nice -n 10 "$bin" run "$root/scenes/shear_pfv.toml" \
    --set particles.file="$pack" --set prepare.enabled=false --set run.strain="$strain" \
    --set run.average_from_strain="$(/usr/bin/python3 -c "print($strain / 2)")" --set run.observe_interval=20 \
    --threads 1 --quiet $opts --out "$out/$name" > "$out/$name.log" 2>&1
}
run reference fluid.rebuild=displacement fluid.rebuild_lag=0 lubrication.rebuild_interval=10 &
run floor fluid.rebuild=displacement fluid.rebuild_lag=0 lubrication.rebuild_interval=10 neighbours.reorder=false
wait
# A lagged build from the positions predicted for its adoption step (fluid.rebuild_predict, the default) and
# from those of the step it starts at ("_now").
names="reference floor"
for tol in 0.1 0.2; do
  run "edges_${tol}_lag0" fluid.rebuild=edges lubrication.rebuild_displacement="$tol" fluid.rebuild_lag=0
  names="$names edges_${tol}_lag0"
  for lag in 25 50 100; do
    common="fluid.rebuild=edges lubrication.rebuild_displacement=$tol fluid.rebuild_lag=$lag"
    # shellcheck disable=SC2086
    run "edges_${tol}_lag$lag" $common fluid.rebuild_predict=true &
    # shellcheck disable=SC2086
    run "edges_${tol}_lag${lag}_now" $common fluid.rebuild_predict=false
    wait
    names="$names edges_${tol}_lag$lag edges_${tol}_lag${lag}_now"
  done
done
/usr/bin/python3 "$root/bench/peers/pfv_rebuild.py" "$out" $names
