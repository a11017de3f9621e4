#!/bin/sh
# The coupled step on 1 and 2 threads, densus against YADE 2023.02a's FlowEngine, side by side in one run
# on the same packing and dt: wall time per step of STEPS shear steps (less a 1-step run: set-up and the
# first network build out), the median of REPS interleaved repetitions.
#   bench/peers/pfv_threads.sh PACK.h5 [REPS] [STEPS] [LAG]
# densus: scenes/shear_pfv.toml (full model: contacts, four lubrication terms, DEM-PFV) and the same with the
# lubrication off (contacts + flow), --threads 1 and 2, fluid.rebuild_lag 0 and LAG (default 25). YADE:
# bench/peers/yade_flow.py, -j 1 and 2, remeshing every 1000 steps (its default meshUpdateInterval) and
# every REMESH steps (default 50, about densus's rate in this transient); YADE's background remesh
# (FlowEngine.multithread = True) crashed here (segmentation fault, 2026-12-22), so it remeshes in its step. PACK.h5: the confined packing of `tools/sweep grid pfv_transient --out OUT` (OUT/runs/pack/pfv/run.h5). Run on an
# idle machine: 2-thread wall times mean nothing when other jobs share the cores. SET="key=value ...": more
# settings for every densus run (e.g. SET=fluid.rebuild_predict=false).
set -eu
pack=${1:?usage: pfv_threads.sh PACK.h5 [REPS] [STEPS] [LAG]}
reps=${2:-3}
steps=${3:-600}
lag=${4:-25}
remesh=${REMESH:-50}
# YADE's implicit lubrication law floods its log after about 1000 steps of this transient (a 2000-step run
# was still writing after 17 minutes): its steps are timed over at most 600.
ysteps=${YADE_STEPS:-$((steps < 600 ? steps : 600))}
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${DENSUS:-$root/build/densus}
tmp=$(mktemp -d)
scene=$root/scenes/shear_pfv.toml
dt=$("$bin" check "$scene" --set particles.file="$pack" --set prepare.enabled=false | sed -n 's/^dt: \([^ ]*\) s.*/\1/p')
eta=$("$bin" check "$scene" --set particles.file="$pack" --set prepare.enabled=false | sed -n 's/.*viscosity \([^ ]*\) Pa s.*/\1/p')
nolub="lubrication.normal=false lubrication.shear=false lubrication.rolling=false lubrication.twisting=false"
densus() {  # label threads settings...: prints "label ms_per_step"
  label=$1
  threads=$2
  shift 2
  opts=""
  # shellcheck disable=SC2086
  for kv in "$@" ${SET:-}; do opts="$opts --set $kv"; done
  for n in 1 "$steps"; do
    /usr/bin/time -f "%e" -o "$tmp/wall$n" "$bin" run "$scene" --set particles.file="$pack" --set prepare.enabled=false \
      --set run.steps="$n" --threads "$threads" $opts --quiet --out "$tmp/$label-$r-$n" > /dev/null 2>&1
  done
  echo "$label $(awk -v s="$steps" 'NR == FNR { a = $1; next } { printf "%.3f", 1e3 * ($1 - a) / (s - 1) }' \
    "$tmp/wall1" "$tmp/wall$steps")"
}
yade_run() {  # label threads remesh [lub]
  label=$1
  out=$(cd "$tmp" && yade -n -j "$2" -x "$root/bench/peers/yade_flow.py" "$pack" "$ysteps" "$dt" ${4:+lub "$eta"} \
    remesh="$3" multithread=0 2>&1 | sed -n 's/^yade FlowEngine \[.*\]: .* step with flow \([0-9.]*\) ms.*/\1/p')
  echo "$label $out"
}
for r in $(seq "$reps"); do
  for t in 1 2; do
    densus "densus_full_t${t}_lag0" "$t" fluid.rebuild_lag=0
    densus "densus_full_t${t}_lag$lag" "$t" fluid.rebuild_lag="$lag"
    densus "densus_nolub_t${t}_lag0" "$t" fluid.rebuild_lag=0 $nolub
    densus "densus_nolub_t${t}_lag$lag" "$t" fluid.rebuild_lag="$lag" $nolub
    [ "${YADE:-1}" = 0 ] && continue
    yade_run "yade_full_t${t}_remesh1000" "$t" 1000 lub
    yade_run "yade_full_t${t}_remesh$remesh" "$t" "$remesh" lub
    yade_run "yade_nolub_t${t}_remesh1000" "$t" 1000
    yade_run "yade_nolub_t${t}_remesh$remesh" "$t" "$remesh"
  done
done > "$tmp/all"
# Median per label, in the order first seen.
awk '{ v[$1] = v[$1] " " $2; if (!($1 in seen)) { seen[$1] = 1; order[++n] = $1 } }
     END { for (i = 1; i <= n; ++i) { k = order[i]; m = split(v[k], a, " "); 
           for (x = 1; x <= m; ++x) for (y = x + 1; y <= m; ++y) if (a[y] + 0 < a[x] + 0) { t = a[x]; a[x] = a[y]; a[y] = t }
           printf "%-28s %8s ms per step (median of %d:%s)\n", k, a[int((m + 1) / 2)], m, v[k] } }' "$tmp/all"
rm -rf "$tmp"
