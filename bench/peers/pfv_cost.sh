#!/bin/sh
# DEM-PFV cost at N = 1000, densus against YADE's FlowEngine on the same packing, interleaved REPS times
# (the machine is shared: compare medians). Usage: bench/peers/pfv_cost.sh PACK.h5 [REPS] [STEPS]
# PACK.h5: the confined packing of `tools/sweep grid pfv_transient --out OUT` (OUT/runs/pack/pfv/run.h5).
# DENSUS_BASE=/path/to/densus also runs that binary (an older build) in the interleave, for an A/B;
# YADE=0 skips the peer. LUB=1 (default) also runs the full model on both sides: densus's shear_pfv.toml
# as it is and YADE's FlowEngine with Law2_ScGeom_ImplicitLubricationPhys (bench/peers/yade_flow.py lub),
# next to the contacts + flow pair (densus with the four lubrication terms off, YADE's Cundall-Strack law).
# DENSUS_SET="key=value ..." adds --set options to every densus run (e.g. a rebuild criterion); OLD=1 also
# runs the full model under the default network rebuild (fluid.rebuild = "displacement", 0.2 radii).
set -eu
pack=${1:?usage: pfv_cost.sh PACK.h5 [REPS] [STEPS]}
reps=${2:-3}
steps=${3:-200}
root=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
main=${DENSUS:-$root/build/densus}  # the binary measured (a copy, so that a rebuild meanwhile does not change it)
dt=$("$main" check "$root/scenes/shear_pfv.toml" --set particles.file="$pack" \
  --set prepare.enabled=false | sed -n 's/^dt: \([^ ]*\) s.*/\1/p')
eta=$("$main" check "$root/scenes/shear_pfv.toml" --set particles.file="$pack" \
  --set prepare.enabled=false | sed -n 's/.*viscosity \([^ ]*\) Pa s.*/\1/p')
nolub="--set lubrication.normal=false --set lubrication.shear=false --set lubrication.rolling=false --set lubrication.twisting=false"
extra=""
for kv in ${DENSUS_SET:-}; do extra="$extra --set $kv"; done
report() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); n = s["steps"]; b = s["flow_builds"]
build = (s["time_flow_triangulation"] + s["time_flow_network"] + s["time_flow_factorisation"]) / b
print("%s: step %.3f ms (%.3f ms without the builds), pore_flow %.3f ms (solve %.3f, forces %.3f) per step; "
      "per build %.3f s (triangulation %.3f, network %.3f, factorisation %.3f), %d builds"
      % (sys.argv[2], 1e3 * s["wall_seconds"] / n, 1e3 * (s["wall_seconds"] - b * build) / n,
         1e3 * s["time_pore_flow"] / n, 1e3 * s["time_flow_solve"] / n,
         1e3 * s["time_flow_forces"] / n, build, s["time_flow_triangulation"] / b, s["time_flow_network"] / b,
         s["time_flow_factorisation"] / b, b))
PY
}
for r in $(seq "$reps"); do
  k=0
  for variant in "$main:full" ${OLD:+$main:fullold} "$main:nolub" ${DENSUS_BASE:+$DENSUS_BASE:full}; do
    bin=${variant%:*}
    model=${variant##*:}
    [ "$model" = full ] && [ "${LUB:-1}" = 0 ] && [ "$bin" = "$main" ] && continue
    opts=$extra
    [ "$model" = nolub ] && opts="$opts $nolub"
    [ "$model" = fullold ] && opts="$opts --set fluid.rebuild=displacement --set lubrication.rebuild_displacement=0.2"
    k=$((k + 1))
    # CPU seconds (user + system) of the run less those of a 1-step run (setup and the first build): the
    # CPU per step, which the other jobs on a shared machine do not inflate as they do the wall times.
    for n in 1 "$steps"; do
      /usr/bin/time -f "%U %S" -o "$tmp/cpu$n" nice -n 10 "$bin" run "$root/scenes/shear_pfv.toml" \
        --set particles.file="$pack" --set prepare.enabled=false --set run.steps="$n" --threads ${THREADS:-1} \
        $opts --quiet --out "$tmp/d$r-$k-$n"
    done
    report "$tmp/d$r-$k-$steps/summary.json" "$bin [$model]"
    awk -v s="$steps" 'NR == FNR { a = $1 + $2; next } { printf "  CPU per step (steps 2-%d): %.3f ms\n", s, 1e3 * ($1 + $2 - a) / (s - 1) }' \
      "$tmp/cpu1" "$tmp/cpu$steps"
  done
  [ "${YADE:-1}" = 0 ] || (cd "$tmp" && nice -n 10 yade -n -j ${THREADS:-1} -x "$root/bench/peers/yade_flow.py" "$pack" "$steps" "$dt" 2>&1 |
    grep '^yade FlowEngine')
  [ "${YADE:-1}" = 0 ] || [ "${LUB:-1}" = 0 ] || (cd "$tmp" && nice -n 10 yade -n -j ${THREADS:-1} -x "$root/bench/peers/yade_flow.py" "$pack" "$steps" "$dt" lub "$eta" 2>&1 |
    grep '^yade FlowEngine\|^yade interactions')
done
rm -rf "$tmp"
