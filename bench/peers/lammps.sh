#!/usr/bin/env bash
# densus against LAMMPS's granular package on the same packing, side by side in one run:
#   bench/peers/lammps.sh [OUT] [N] [STEPS] [REPS]
# The packing: scenes/shear_dry.toml with N spheres (default 32 000), confined by densus's own preparation
# (not tiled), its first shear frame (OUT/pack). densus: `densus run --restart OUT/pack` for STEPS steps on 1
# and 2 threads (the loop users run; particle-steps per second from summary.json); LAMMPS:
# bench/peers/lammps_shear.py on the same frame (the same spheres, contact law, dt, plates' speed and normal
# stress), 1 and 2 MPI ranks (particle-steps per second from its "Loop time"). REPS interleaved repetitions,
# medians. Needs Debian's lammps (apt-get install lammps). Run it on an otherwise idle machine.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/lammps}
n=${2:-32000}
steps=${3:-2000}
reps=${4:-3}
py=/usr/bin/python3
mkdir -p "$out"
if [[ ! -f $out/pack/restart.h5 ]]; then
  "$root/build/densus" run "$root/scenes/shear_dry.toml" --set particles.count="$n" --set run.steps=1 \
    --out "$out/pack" --overwrite --quiet
fi
: > "$out/rates"
for r in $(seq "$reps"); do
  for t in 1 2; do
    rm -rf "$out/d$t"
    "$root/build/densus" run --restart "$out/pack" --out "$out/d$t" --set run.steps=$((steps + 1)) --threads "$t" \
      --quiet > /dev/null
    echo "densus_threads$t $($py -c "import json; print(json.load(open('$out/d$t/summary.json'))['particle_steps_per_second'])")" >> "$out/rates"
    echo "lammps_ranks$t $($py "$root/bench/peers/lammps_shear.py" "$out/pack/run.h5" "$steps" "$out/l$t" "$t" | awk '{print $NF}')" >> "$out/rates"
  done
done
$py - "$out/rates" "$n" <<'PY'
import sys, statistics
rates = {}
for line in open(sys.argv[1]):
    k, v = line.split()
    rates.setdefault(k, []).append(float(v))
print(f"N = {sys.argv[2]}: particle-steps per second, median of {len(next(iter(rates.values())))}")
for k, v in rates.items():
    print(f"  {k:16s} {statistics.median(v) / 1e6:7.2f} M   ({', '.join(f'{x / 1e6:.2f}' for x in v)})")
for t in (1, 2):
    d, l = statistics.median(rates[f"densus_threads{t}"]), statistics.median(rates[f"lammps_ranks{t}"])
    print(f"  densus / LAMMPS on {t}: {d / l:.2f}")
PY
