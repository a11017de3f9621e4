# Permeability of a packing by YADE 2023.02a's PeriodicFlowEngine, the reference implementation of DEM-PFV,
# on the same spheres and boundaries as densus_permeability:
#   yade -n -j 1 -x bench/peers/yade_permeability.py PACKING.csv [THROATS.csv]
# PACKING.csv: rows x,y,z,r between a bottom plate at y = 0 and a top plate at y = H, periodic in x and z, with
# its box in PACKING.csv.json (bench/peers/packings.py). Boundaries: x and z periodic; the plates are walls
# with p = 1 at the bottom and p = 0 at the top, no-slip (slipBoundary = False: densus's plates are no-slip;
# YADE's default, slip, drops the wall from the wetted surface and scales R_h); eta = 1, permeabilityFactor
# (alpha) = 1, CHOLMOD (useSolver = 3), YADE's own clamps (clampKValues, [1e-4, 100] of its mean). The
# periodic cell is taller than the packing by one H above and below, so that no image along y reaches the
# packing; the spheres do not move; one step. Prints the pore count and k = eta Q H / (A dp) from the flux
# through the top wall. THROATS.csv (optional): one row per throat (both sides), the cell's 4 body ids and
# the facet index, conductance, for throat-by-throat comparisons.
import json
import sys

import numpy as np
from yade import O, Matrix3, Vector3, utils
from yade.wrapper import *

packing = sys.argv[1] if len(sys.argv) > 1 else "random.csv"
throats_out = sys.argv[2] if len(sys.argv) > 2 else None
box = json.load(open(packing + ".json"))
Lx, H, Lz = box["Lx"], box["H"], box["Lz"]
rows = np.loadtxt(packing, delimiter=",", ndmin=2)
margin = H
O.periodic = True
O.cell.hSize = Matrix3(Lx, 0, 0, 0, H + 2 * margin, 0, 0, 0, Lz)
mat = O.materials.append(FrictMat(young=1e6, poisson=0.5, frictionAngle=0.5, density=2500))
bottom = O.bodies.append(utils.wall(margin, axis=1, sense=1, material=mat))
top = O.bodies.append(utils.wall(margin + H, axis=1, sense=-1, material=mat))
for x, y, z, r in rows:
    b = utils.sphere(Vector3(x, y + margin, z), r, material=mat, fixed=True)
    O.bodies.append(b)

flow = PeriodicFlowEngine(
    dead=False,
    useSolver=3,
    permeabilityFactor=1.0,
    viscosity=1.0,
    slipBoundary=False,
    wallIds=[-1, -1, bottom, top, -1, -1],
    boundaryUseMaxMin=[0, 0, 0, 0, 0, 0],
    bndCondIsPressure=[0, 0, 1, 1, 0, 0],
    bndCondValue=[0, 0, 1, 0, 0, 0],
    meshUpdateInterval=-1,
    defTolerance=-1,
)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], allowBiggerThanPeriod=True),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    flow,
    NewtonIntegrator(damping=0),
]
O.dt = 1e-8
O.step()
q_top = flow.getBoundaryFlux(top)
q_bottom = flow.getBoundaryFlux(bottom)
k = 1.0 * abs(q_top) * H / (Lx * Lz * 1.0)
print(f"YADE pores {flow.nCells()} k = {k:.9g} m^2 (Q_top {q_top:.6g}, Q_bottom {q_bottom:.6g})")
if throats_out:
    with open(throats_out, "w") as f:
        f.write("v0,v1,v2,v3,facet,conductance\n")
        for c in range(flow.nCells()):
            ids = [int(i) - 2 for i in flow.getVertices(c)]  # body ids; spheres start after the 2 walls
            for j in range(4):
                f.write(f"{ids[0]},{ids[1]},{ids[2]},{ids[3]},{j},{flow.getConductivity(c, j):.17g}\n")
