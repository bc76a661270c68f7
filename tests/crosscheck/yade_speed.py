# YADE side of the speed comparison: `yade -j THREADS -n -x yade_speed.py CASE.json SPECIMEN.csv OUT.json`.
#
# The same bonded sheet and engines as yade_strip.py (CohFrictMat fragile bonds found by setCohesionNow on the
# first step, grip spheres kinematic, free spheres with rotations blocked, Cundall local damping), the moving
# grip pulled at CASE's speed, but nothing in Python per step: the timed part is O.run(steps, True) alone, so
# the time is YADE's C++ engine loop (collider, Ig2/Ip2/Law2 per interaction, NewtonIntegrator).
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # yade -x: argv[0] is this script
from yade_sheet import load_sheet  # noqa: E402

cfg = json.load(open(sys.argv[1]))
spec_path, out_path = sys.argv[2], sys.argv[3]

free, fixed, moving = load_sheet(cfg, spec_path)

bo1 = Bo1_Sphere_Aabb(aabbEnlargeFactor=1.01)
ig2 = Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=1.01)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([bo1]),
    InteractionLoop([ig2], [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False)],
                    [Law2_ScGeom6D_CohFrictPhys_CohesionMoment()]),
    NewtonIntegrator(damping=cfg["local_damping"]),
]
O.dt = cfg["dt_s"]
O.run(1, True)  # bonds made
bo1.aabbEnlargeFactor = -1
ig2.interactionDetectionFactor = 1
for bid in moving:
    O.bodies[bid].state.vel = Vector3(cfg["speed_m_s"], 0, 0)
bonds = sum(1 for i in O.interactions if i.isReal)
O.run(cfg["warmup_steps"], True)
t0 = time.time()
O.run(cfg["steps"], True)
wall = time.time() - t0
json.dump({"yade_version": yade.config.version, "threads": O.numThreads, "particles": len(O.bodies),
           "interactions": bonds, "steps": cfg["steps"], "wall_seconds": wall,
           "ns_per_interaction_step": wall * 1e9 / (cfg["steps"] * bonds)}, open(out_path, "w"))
