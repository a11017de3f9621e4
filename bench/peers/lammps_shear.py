#!/usr/bin/python3
"""LAMMPS (Debian's `lammps`, GRANULAR package) on a densus packing, for a side-by-side throughput figure.

    lammps_shear.py RUN.h5 STEPS OUT_DIR [NPROCS]

RUN.h5: a densus run.h5 whose first frame is the packing (e.g. the confined N = 32 000 packing of
scenes/shear_dry.toml, bench/peers/lammps.sh). The same spheres (radius, density 2500 kg/m^3) in the same box,
periodic in x and z, sheared as densus's cell is: the spheres densus glued to its plates (body 1 and 2) are
LAMMPS's plates, the bottom layer moved at -V/2 along x (fix move), the top one at +V/2 with its mean normal
force servoed to the normal stress (fix setforce on x and z, fix aveforce on y: every top sphere gets the
layer's mean force plus -sigma A / N_top), V = the plates' speed of the densus run; the same linear contact law at the mean radius: k_n =
5e5 a_mean N/m (densus: k_n/a = 5e5 Pa with its per-pair radius), k_t = 0.5 k_n, Coulomb friction tan 30 deg,
no damping (densus's contact has none either); the same time step (the run's /restart dt); neighbour skin 0.3
mean radii (densus's), binned, rebuilt when a sphere has moved half the skin. densus's contacts act from a
gap h < eps a (roughness eps = 0.035), LAMMPS's from h < 0: the radii are scaled by 1 + eps/2 (the density by
its inverse cube, the same masses), so the same pairs touch. Differences that remain: no glued layers and no
moving top plane (a fixed frictional plane at 1.02 H catches a free sphere that would slip through the top
layer; the bottom plane is at y = 0 and moves with the bottom layer), and the top layer's spheres turn
(densus's glued spheres move with their plate). Prints `lammps: N STEPS NPROCS loop_seconds particle_steps_per_second`, from LAMMPS's
own "Loop time" line. NPROCS > 1 runs `mpirun -np NPROCS` (the Debian build has MPI, no OpenMP styles).
"""
import os
import re
import subprocess
import sys

import h5py
import numpy as np


def main(run_h5, steps, out, nprocs=1):
    os.makedirs(out, exist_ok=True)
    with h5py.File(run_h5, "r") as f:
        pos = f["particles/grains/position/value"][0]
        rad = f["particles/grains/radius/value"][0]
        vel = f["particles/grains/velocity/value"][0]
        Lx, H, Lz = (float(x) for x in f["particles/grains/box/edges/value"][0])
        dt = float(f["restart"].attrs["dt"])
        body = f["particles/grains/body/value"][0]
        import tomllib

        scene = tomllib.loads(f["parameters"].attrs["scene"].decode() if isinstance(f["parameters"].attrs["scene"], bytes)
                              else str(f["parameters"].attrs["scene"]))
    sigma = float(scene.get("shear", {}).get("normal_stress", 750.0))
    # The plates' speed: the glued spheres move with their plate (body 1 bottom, 2 top).
    V = float(np.mean(vel[body == 2, 0]) - np.mean(vel[body == 1, 0])) if np.any(body == 2) else 0.0
    eps = 0.035
    rad = rad * (1 + eps / 2)
    density = 2500.0 / (1 + eps / 2) ** 3
    a = float(np.mean(rad))
    kn, kt, mu = 5e5 * a, 0.5 * 5e5 * a, float(np.tan(np.radians(30)))
    n = len(rad)
    data = os.path.join(out, "pack.data")
    with open(data, "w") as d:
        d.write(f"densus packing\n\n{n} atoms\n1 atom types\n\n")
        d.write(f"0 {Lx!r} xlo xhi\n{-0.5 * H!r} {1.5 * H!r} ylo yhi\n0 {Lz!r} zlo zhi\n\nAtoms # sphere\n\n")
        for k in range(n):
            x = pos[k] - np.floor(pos[k] / [Lx, np.inf, Lz]) * [Lx, 0, Lz]
            d.write(f"{k + 1} 1 {2 * rad[k]!r} {density!r} {x[0]!r} {x[1]!r} {x[2]!r}\n")
        d.write("\nVelocities\n\n")
        for k in range(n):
            d.write(f"{k + 1} {vel[k, 0]!r} {vel[k, 1]!r} {vel[k, 2]!r} 0 0 0\n")
    inp = os.path.join(out, "in.shear")
    with open(inp, "w") as s:
        s.write(f"""units si
atom_style sphere
boundary p f p
newton off
comm_modify vel yes
read_data {data}
pair_style gran/hooke/history {kn!r} {kt!r} 0.0 0.0 {mu!r} 0
pair_coeff * *
neighbor {0.3 * a!r} bin
neigh_modify delay 0 every 1 check yes
group bottom id {" ".join(str(k + 1) for k in np.flatnonzero(body == 1))}
group top id {" ".join(str(k + 1) for k in np.flatnonzero(body == 2))}
group moving subtract all bottom
fix integrate moving nve/sphere
fix bottom_plate bottom move linear {-0.5 * V!r} 0.0 0.0
velocity top set {0.5 * V!r} NULL 0.0
fix top_xz top setforce 0.0 NULL 0.0
fix top_servo top aveforce NULL {-sigma * Lx * Lz / max(1, int(np.sum(body == 2)))!r} NULL
fix bottom_plane moving wall/gran hooke/history {kn!r} {kt!r} 0.0 0.0 {mu!r} 0 yplane 0.0 NULL shear x {-0.5 * V!r}
fix top_catch moving wall/gran hooke/history {kn!r} {kt!r} 0.0 0.0 {mu!r} 0 yplane NULL {1.02 * H!r}
timestep {dt!r}
compute contacts all contact/atom
compute ncontact all reduce sum c_contacts
thermo_style custom step atoms c_ncontact press
thermo {max(steps // 4, 1)}
run {steps}
""")
    cmd = ["lmp", "-in", inp, "-log", os.path.join(out, "log.lammps"), "-screen", "none"]
    if nprocs > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(nprocs)] + cmd
    subprocess.run(cmd, check=True, cwd=out)
    text = open(os.path.join(out, "log.lammps")).read()
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    if not m:
        sys.exit("lammps_shear.py: no 'Loop time' line in log.lammps")
    loop, procs, nsteps, atoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    print(f"lammps: N {atoms} steps {nsteps} nprocs {procs} loop_seconds {loop:.3f} "
          f"particle_steps_per_second {atoms * nsteps / loop:.4g}")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4]) if len(sys.argv) > 4 else 1)
