#!/usr/bin/env bash
# The mu(Iv) sweeps of the lubricated cell (about 25 min on 2 cores). Results: OUT/<series>/sweep.csv and plots.
#   bench/sweeps/iv_sweeps.sh [OUT] [series ...]     series: full variants stress rate cutoff low_inertia
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-out/sweeps}
shift || true
series=${*:-full variants stress rate cutoff}
scene=scenes/shear_lub.toml
sweep() { tools/sweep run "$scene" --jobs 2 --threads 1 "$@"; }
ivs=0.005,0.01,0.02,0.05,0.1,0.2,0.3,0.45
for s in $series; do
  case $s in
    full)  # the paper's series: I = 0.14, Iv by viscosity, full pair model (N+S+R+T)
      sweep --out "$out/full" --label "N+S+R+T" --grid fluid.viscous_number=$ivs ;;
    variants)  # model variants at I = 0.14
      sweep --out "$out/N" --label "N" --grid fluid.viscous_number=0.02,0.1,0.2,0.45 \
        --set lubrication.shear=false --set lubrication.rolling=false --set lubrication.twisting=false
      sweep --out "$out/NS" --label "N+S" --grid fluid.viscous_number=0.02,0.1,0.2,0.45 \
        --set lubrication.rolling=false --set lubrication.twisting=false
      sweep --out "$out/NSR" --label "N+S+R" --grid fluid.viscous_number=0.02,0.1,0.2,0.45 \
        --set lubrication.twisting=false ;;
    stress)  # Iv by normal stress: eta and gammadot of the Iv = 0.1, I = 0.14 run held fixed
      sweep --out "$out/by_stress" --label "by T_y" --set fluid.viscosity=48.849 --set shear.shear_rate=1.53555 \
        --set run.strain=4 --set run.average_from_strain=1.5 --grid shear.normal_stress=3750,1500,750,375 ;;
    rate)  # Iv by shear rate: eta and T_y held fixed
      sweep --out "$out/by_rate" --label "by gammadot" --set fluid.viscosity=48.849 --set run.strain=4 \
        --set run.average_from_strain=1.5 --grid shear.shear_rate=0.30711,0.76778,1.53555,3.0711 ;;
    low_inertia)  # the viscous regime needs I/Iv small (the paper: I/Iv <= 5): the low-Iv end at lower I
      sweep --out "$out/I005" --label "N+S+R+T, I = 0.05" --set shear.inertial_number=0.05 \
        --grid fluid.viscous_number=0.005,0.01,0.02,0.05
      sweep --out "$out/I002" --label "N+S+R+T, I = 0.02" --set shear.inertial_number=0.02 \
        --grid fluid.viscous_number=0.005,0.01 ;;
    cutoff)  # pairs from the distance cut-off instead of the triangulation
      sweep --out "$out/cutoff" --label "cut-off 0.5a" --set lubrication.pairs=cutoff \
        --grid fluid.viscous_number=0.1,0.2 ;;
    *) echo "unknown series $s" >&2; exit 2 ;;
  esac
done
