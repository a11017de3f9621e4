# YADE 2023.02a peer of densus's shear steps, for timing on the same machine.
#   yade -n -j THREADS -x bench/peers/yade_shear.py RUN.h5 STEPS [lub ETA]
# RUN.h5: a densus run of scenes/shear_dry.toml (the packing confined under 750 Pa is its first frame).
# Same spheres, same contact law (YADE's FrictPhys gives k_n = 2 E a1 a2/(a1 + a2), so E = k_n/a = 5e5 Pa
# and poisson = k_s/k_n = 0.5 reproduce densus's per-pair stiffnesses), friction 30 deg, no damping, the
# same dt. YADE shears periodic packings homogeneously (cell velocity gradient, Lees-Edwards-like) rather
# than between glued plates, so this compares the cost per particle-step of the same contact network.
# With "lub ETA": Law2_ScGeom_ImplicitLubricationPhys (normal, shear, rolling, twisting) with eta = ETA
# and roughness eps = 0.035, pairs from the distance criterion (interaction range 1.5 radii).
import sys
import time

import h5py
import numpy as np
from yade import O, Matrix3, Vector3, utils
from yade.wrapper import *

run_h5, steps = sys.argv[1], int(sys.argv[2])
lub = len(sys.argv) > 3 and sys.argv[3] == "lub"
eta = float(sys.argv[4]) if lub else 0.0

with h5py.File(run_h5, "r") as f:
    pos = f["particles/grains/position/value"][0]
    rad = f["particles/grains/radius/value"][0]
    Lx, H, Lz = f["particles/grains/box/edges/value"][0]
    dt = float(f["restart"].attrs["dt"]) if not lub else None

O.periodic = True
# y: the plate gap, padded so that spheres near the plates do not meet their periodic images at once
O.cell.hSize = Matrix3(Lx, 0, 0, 0, H + 0.1, 0, 0, 0, Lz)
mat = O.materials.append(FrictMat(young=5e5, poisson=0.5, frictionAngle=np.radians(30), density=2500))
# YADE's lubrication law needs every film open at its first step (u > 0); densus's confined packing has a
# few pairs at h slightly below 0 (its contacts act from h < eps), so the lubricated peer shrinks radii 2 %.
shrink = 0.98 if lub else 1.0
for p, r in zip(pos, rad):
    O.bodies.append(utils.sphere(Vector3(*p), float(r) * shrink, material=mat))

factor = 1.5 if lub else 1.0
if lub:
    phys = Ip2_FrictMat_FrictMat_LubricationPhys(eta=eta, eps=0.035)
    law = Law2_ScGeom_ImplicitLubricationPhys(activateTangencialLubrication=True, activateTwistLubrication=True,
                                              activateRollLubrication=True, theta=1, resolution=2)
else:
    phys = Ip2_FrictMat_FrictMat_FrictPhys()
    law = Law2_ScGeom_FrictPhys_CundallStrack()
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=factor)], verletDist=-0.3),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=factor)], [phys], [law]),
    NewtonIntegrator(damping=0.0),
]
# the densus dry time step (shear phase) or, with lubrication, densus's value passed on the command line
O.dt = dt if dt else float(sys.argv[5])
gammadot = 0.0548409 if not lub else 1.53555
O.cell.velGrad = Matrix3(0, gammadot, 0, 0, 0, 0, 0, 0, 0)
O.run(200, True)  # start-up: collider, first interactions
t0, c0 = time.perf_counter(), time.process_time()
O.run(steps, True)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0  # cpu: all of the process's threads
n = len(O.bodies)
print("yade: N=%d steps=%d threads=%d wall=%.3f s cpu=%.3f s particle_steps_per_second=%.4g per_cpu_second=%.4g "
      "interactions=%d" % (n, steps, O.numThreads, wall, cpu, n * steps / wall, n * steps / cpu, len(O.interactions)))
sys.exit(0)
