# YADE 2023.02a FlowEngine peer of densus's DEM-PFV step, for timing on the same machine.
#   yade -n -j 1 -x bench/peers/yade_flow.py RUN.h5 STEPS DT [lub ETA]
# RUN.h5: a densus run.h5 of the confined packing (its first frame), e.g. the pack of
# `tools/sweep grid pfv_transient` (OUT/runs/pack/pfv/run.h5). Same spheres in the same box, but YADE's
# FlowEngine is not periodic (its periodic engine aborted at the first remesh here): six aabb walls close the box, p = 0 on
# the top wall (y max), no flux elsewhere, CHOLMOD (useSolver = 3), alpha = permeabilityFactor = 100,
# eta = 0.1 Pa s. The spheres get the affine shear velocity of the plates (V/2 = 1.5 m/s at the walls)
# plus a random fluctuation (0.1 m/s per component, seeded; affine simple shear alone changes no volume),
# so the right-hand side is not zero. Timed: STEPS steps with the flow engine on (no remesh inside:
# meshUpdateInterval and defTolerance off) against the same steps with it dead, and one forced remesh.
# With "lub ETA", the paper's full model as its authors run it in YADE: the pair law is
# Law2_ScGeom_ImplicitLubricationPhys (Ip2_FrictMat_FrictMat_LubricationPhys: normal, shear, rolling and
# twisting lubrication, eta = ETA, roughness eps = 0.035, linear contact, theta = 0.5 as densus's midpoint
# rule), pairs from the distance criterion (interaction range 1.5 radii, as bench/peers/yade_shear.py);
# YADE's law needs every film open at its first step, so the radii shrink 2 %. The six aabb walls around
# the spheres bound the flow engine's domain only: a box-sphere pair is created at contact (u < 0), which
# this law refuses (NaN forces), so the walls are kept out of the collider; the forced remesh is timed
# first, before the spheres drift past the x walls.
import sys
import time

import h5py
import numpy as np
from yade import O, Vector3, utils
from yade.wrapper import *

# Trailing key=value options: remesh=N remeshes every N steps in the timed ones too (YADE's default
# meshUpdateInterval is 1000; densus remeshes every 40-70 steps in this transient), multithread=1 remeshes
# in YADE's background thread (FlowEngine.multithread).
opts = dict(a.split("=", 1) for a in sys.argv[1:] if "=" in a)
args = [a for a in sys.argv[1:] if "=" not in a]
run_h5, steps, dt = args[0], int(args[1]), float(args[2])
lub = len(args) > 3 and args[3] == "lub"
eta = float(args[4]) if lub else 0.0
remesh = int(opts.get("remesh", -1))
multithread = opts.get("multithread", "0") == "1"
shrink = 0.98 if lub else 1.0
factor = 1.5 if lub else 1.0
with h5py.File(run_h5, "r") as f:
    pos = f["particles/grains/position/value"][0]
    rad = f["particles/grains/radius/value"][0]
    Lx, H, Lz = f["particles/grains/box/edges/value"][0]
y0 = float(np.min(pos[:, 1] - rad))  # the bottom plate touches the lowest sphere
mat = O.materials.append(FrictMat(young=5e5, poisson=0.5, frictionAngle=np.radians(30), density=2500))
if lub:
    # densus's spheres are wrapped into the periodic x and z: some cross x = 0 or z = 0 and would start
    # inside a wall, where the lubrication law has no open film; the walls go around the spheres instead.
    lo, hi = np.min(pos - shrink * rad[:, None], axis=0), np.max(pos + shrink * rad[:, None], axis=0)
    gap = 0.01 * float(np.min(rad))
    walls = utils.aabbWalls([Vector3(*(lo - gap)), Vector3(*(hi + gap))], thickness=0, material=mat)
else:
    walls = utils.aabbWalls([Vector3(0, y0, 0), Vector3(Lx, y0 + H, Lz)], thickness=0, material=mat)
wall_ids = O.bodies.append(walls)
rng = np.random.default_rng(3)
for p, r in zip(pos, rad):
    b = utils.sphere(Vector3(*p), float(r) * shrink, material=mat)
    dv = rng.uniform(-0.1, 0.1, 3)
    b.state.vel = Vector3(3.0 * ((p[1] - y0) / H - 0.5) + dv[0], dv[1], dv[2])
    O.bodies.append(b)
flow = FlowEngine(dead=False, useSolver=3, permeabilityFactor=100, viscosity=0.1, meshUpdateInterval=-1,
                  defTolerance=-1, multithread=multithread, boundaryUseMaxMin=[0, 0, 0, 0, 0, 0], wallIds=list(wall_ids),
                  bndCondIsPressure=[0, 0, 0, 1, 0, 0], bndCondValue=[0, 0, 0, 0, 0, 0])
if lub:
    phys = Ip2_FrictMat_FrictMat_LubricationPhys(eta=eta, eps=0.035)
    law = Law2_ScGeom_ImplicitLubricationPhys(activateTangencialLubrication=True,
                                              activateTwistLubrication=True, activateRollLubrication=True,
                                              theta=0.5, resolution=1)
else:
    phys, law = Ip2_FrictMat_FrictMat_FrictPhys(), Law2_ScGeom_FrictPhys_CundallStrack()
bounds = [Bo1_Sphere_Aabb(aabbEnlargeFactor=factor)] + ([] if lub else [Bo1_Box_Aabb()])
O.engines = [
    ForceResetter(),
    InsertionSortCollider(bounds, verletDist=-0.3),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=factor), Ig2_Box_Sphere_ScGeom()], [phys],
                    [law]),
    flow,
    NewtonIntegrator(damping=0.0),
]
O.dt = dt
t0 = time.perf_counter()
O.run(1, True)  # first triangulation, conductances, factorisation
first = time.perf_counter() - t0
O.run(10, True)
flow.updateTriangulation = True
t0 = time.perf_counter()
O.run(1, True)
remesh_step = time.perf_counter() - t0
O.run(2, True)
flow.meshUpdateInterval = remesh
t0, c0 = time.perf_counter(), time.process_time()
O.run(steps, True)
flow.meshUpdateInterval = -1
with_flow, with_flow_cpu = time.perf_counter() - t0, time.process_time() - c0
pressure_at_centre = flow.getPorePressure(Vector3(0.5 * Lx, y0 + 0.5 * H, 0.5 * Lz))
flow.dead = True
O.run(10, True)
t0, c0 = time.perf_counter(), time.process_time()
O.run(steps, True)
without, without_cpu = time.perf_counter() - t0, time.process_time() - c0
n = len(pos)
model = "full model (lubrication)" if lub else "contacts"
print("yade interactions: %d (real %d)" % (len(O.interactions), sum(1 for i in O.interactions if i.isReal)))
print("yade FlowEngine [%s, remesh %d, multithread %d]: N=%d steps=%d threads=%d first step %.3f s, forced remesh step %.3f s, step with flow "
      "%.3f ms, without %.3f ms, flow part %.3f ms per step, pressure at the centre %.3g Pa"
      % (model, remesh, multithread, n, steps, O.numThreads, first, remesh_step, 1e3 * with_flow / steps, 1e3 * without / steps,
         1e3 * (with_flow - without) / steps, pressure_at_centre))
# Process CPU time (all threads; -j 1): on a shared machine the wall time counts the other jobs too.
print("yade FlowEngine CPU [%s]: step with flow %.3f ms, without %.3f ms, flow part %.3f ms per step"
      % (model, 1e3 * with_flow_cpu / steps, 1e3 * without_cpu / steps, 1e3 * (with_flow_cpu - without_cpu) / steps))
sys.exit(0)
