# YADE side of the tensile cross-checks (the strip, the paper's Type IV): run by
# `yade -j 1 -n -x yade_strip.py CASE.json SPECIMEN.csv OUT.json`.
#
# A one-layer specimen of bonded spheres (hexagonal packing) with gmdem's protocol: the spheres of SPECIMEN.csv
# (written by crosscheck_gmdem from the same job file gmdem runs, so the lattice and the grip zones are the
# same sphere for sphere) are bonded where they touch (setCohesionNow in the first step); grip spheres move
# rigidly (blockedDOFs xyzXYZ; the moving grip at constant speed along +x, imposed after the first force
# computation as in gmdem and yade_pair.py, the other grip at rest); free spheres have their rotations blocked
# (blockedDOFs XYZ: the paper restricts rotations) unless CASE's rotations is true, and Cundall local damping
# (NewtonIntegrator.damping).
# The time step is gmdem's (given in CASE.json); avoid_granular_ratcheting sets
# Ig2_Sphere_Sphere_ScGeom6D.avoidGranularRatcheting (YADE's default True; see yade_pair.py).
#
# Recorded like gmdem's loading loop (engine/protocol/loading.cpp): after each step, the grip force is minus
# the x force the bonds put on the moving grip (computed from the positions at the start of the step) and the
# travel is the first moving-grip sphere's x minus its start; the peak is taken over every step; a curve point
# every record_every steps; the run stops when the force has dropped below stop_force_fraction of the peak
# after bonds broke (and 1 % of the travel limit past the peak), or at the travel limit.
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # yade -x: argv[0] is this script
from yade_sheet import load_sheet, past_the_peak, run_loading  # noqa: E402

cfg = json.load(open(sys.argv[1]))
spec_path, out_path = sys.argv[2], sys.argv[3]

free, fixed, moving = load_sheet(cfg, spec_path)
probe = moving[0]
x0 = O.bodies[probe].state.pos[0]

res = {"peak_force_N": 0.0, "travel_at_peak_m": 0.0, "step_at_peak": 0, "curve": [], "stop_reason": "step limit",
       "curve_columns": ["step", "travel_m", "force_N", "broken_bonds", "kinetic_J", "elastic_J"]}
st = {"bonds": None, "stop": False}
law = Law2_ScGeom6D_CohFrictPhys_CohesionMoment()


def start():
    for bid in moving:
        O.bodies[bid].state.vel = Vector3(cfg["speed_m_s"], 0, 0)
    starter.dead = True


def broken_count():
    intact = sum(1 for i in O.interactions if i.isReal and not i.phys.cohesionBroken)
    return st["bonds"] - intact


def record():
    it = O.iter + 1  # steps done, this one included (O.iter counts up after the engines ran)
    if st["bonds"] is None:
        st["bonds"] = sum(1 for i in O.interactions if i.isReal and not i.phys.cohesionBroken)
        res["bonds"] = st["bonds"]
    force = -sum(O.forces.f(b)[0] for b in moving)
    travel = O.bodies[probe].state.pos[0] - x0
    if force > res["peak_force_N"]:
        res["peak_force_N"], res["travel_at_peak_m"], res["step_at_peak"] = force, travel, it
    if it % cfg["record_every"] == 0:
        nb = broken_count()
        ke = kineticEnergy()
        ee = law.normElastEnergy() + law.shearElastEnergy()
        res["curve"].append([it, travel, force, nb, ke, ee])
        if past_the_peak(cfg, res, it, travel, force, nb):
            res["stop_reason"] = "force dropped below %g of the peak" % cfg["stop_force_fraction"]
            st["stop"] = True
    if travel >= cfg["max_travel_m"]:
        res["stop_reason"] = "travel limit"
        st["stop"] = True
    if st["stop"]:
        res["broken_bonds"] = broken_count()
        res["steps"] = it
        O.pause()


run_loading(cfg, res, law)
res.setdefault("broken_bonds", broken_count())
res["particles"] = len(O.bodies)
json.dump(res, open(out_path, "w"))
