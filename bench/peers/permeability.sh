#!/usr/bin/env bash
# Permeability of densus's pore network against YADE 2023.02a's PeriodicFlowEngine on the same packings
# (the reference implementation of DEM-PFV), side by side in one run:
#   bench/peers/permeability.sh [OUT_DIR] [JITTERS]
# Packings (bench/peers/packings.py): the confined N = 1000 packing of scenes/shear_dry.toml (its first
# shear frame), simple cubic at phi 0.22 and 0.34 (512 spheres) and FCC at a lattice fraction of 0.60 (500
# spheres), the lattices at each jitter of JITTERS (default "1e-3"; e.g. "1e-4 1e-3 1e-2" for the jitter
# dependence). Both codes: x and z periodic, p = 1 on the bottom plate, 0 on the top, no-slip plates, eta = 1,
# alpha = 1, conductances clamped at their own defaults, spheres at rest, k = eta Q H / (A dp). Prints one
# row per packing: pores of each, k of each and their ratio, then the throat-by-throat comparison
# (bench/peers/throats.py). Needs build/densus_permeability and yade (apt-get install yade).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$root/out/permeability}
jitters=${2:-1e-3}
py=/usr/bin/python3
mkdir -p "$out"
cd "$out"
if [[ ! -f pack/run.h5 ]]; then
  "$root/build/densus" run "$root/scenes/shear_dry.toml" --set run.strain=0.001 --set run.average_from_strain=0 --out pack > pack.log 2>&1
fi
$py "$root/bench/peers/packings.py" random pack/run.h5 random.csv > /dev/null
names=(random)
for j in $jitters; do
  $py "$root/bench/peers/packings.py" sc 0.22 8 8 "sc22_j$j.csv" "$j" > /dev/null
  $py "$root/bench/peers/packings.py" sc 0.34 8 8 "sc34_j$j.csv" "$j" > /dev/null
  $py "$root/bench/peers/packings.py" fcc 0.60 5 5 "fcc60_j$j.csv" "$j" > /dev/null
  names+=("sc22_j$j" "sc34_j$j" "fcc60_j$j")
done
printf "%-14s %6s %7s %7s %14s %14s %9s\n" packing N phi pores k_densus k_YADE ratio
for p in "${names[@]}"; do
  read -r Lx H Lz N phi <<< "$($py -c "import json; b = json.load(open('$p.csv.json')); print(repr(b['Lx']), repr(b['H']), repr(b['Lz']), b['N'], b['phi'])")"
  "$root/build/densus_permeability" --throats "densus_$p.throats" "$root/scenes/shear_dry.toml" \
    "particles.file=$out/$p.csv" "box.length_x=$Lx" "box.length_z=$Lz" "box.height=$H" prepare.enabled=false \
    fluid.alpha=1 fluid.viscosity=1 > "densus_$p.log" 2>&1
  yade -n -j 1 -x "$root/bench/peers/yade_permeability.py" "$p.csv" "yade_$p.throats" > "yade_$p.log" 2>&1
  kd=$(sed -n 's/^k scene.*: k = \([^ ]*\) m^2.*/\1/p' "densus_$p.log" | tail -n 1)
  pd=$(sed -n 's/^k scene.* of \([0-9]*\) throats.*/\1/p' "densus_$p.log" | tail -n 1)
  ky=$(sed -n 's/^YADE pores [0-9]* k = \([^ ]*\) m^2.*/\1/p' "yade_$p.log")
  py_=$(sed -n 's/^YADE pores \([0-9]*\) .*/\1/p' "yade_$p.log")
  printf "%-14s %6s %7.4f %7s %14.7g %14.7g %9.5f   (YADE %s pores)\n" "$p" "$N" "$phi" "$((pd / 2))" "$kd" "$ky" \
    "$($py -c "print($kd / $ky)")" "$py_"
done
for p in "${names[@]}"; do
  echo "== $p"
  $py "$root/bench/peers/throats.py" "densus_$p.throats" "yade_$p.throats"
done
