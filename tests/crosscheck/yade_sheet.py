# The bonded sheet the YADE scripts build (yade_strip.py, yade_disc.py, yade_speed.py), and the loading run
# and stop rule yade_strip.py and yade_disc.py share: CohFrictMat with fragile bonds and
# CASE's Table 3 values, and gmdem's spheres from SPECIMEN.csv (x, y, z, radius, tag: 0 free, 1 fixed grip,
# 2 moving grip, 3 clamped disc ring). Grip spheres are kinematic; free spheres have their rotations blocked (the paper's setting,
# gmdem's rotations: false) unless CASE has "rotations": true (YADE's default for spheres; gmdem's rotations:
# true with moment_transfer: false, since momentRotationLaw is off).
import math
import time

import yade.config
from yade import O
from yade.utils import sphere
from yade.wrapper import (CohFrictMat, Bo1_Sphere_Aabb, ForceResetter, InsertionSortCollider, InteractionLoop,
                          Ig2_Sphere_Sphere_ScGeom6D, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, NewtonIntegrator,
                          PyRunner)


def load_sheet(cfg, spec_path):
    """Appends the material and the spheres to O; returns the body ids (free, fixed, moving)."""
    mat = O.materials.append(CohFrictMat(
        young=cfg["E_Pa"], poisson=cfg["alpha"], density=cfg["density_kg_m3"],
        frictionAngle=math.radians(cfg["friction_angle_deg"]),
        normalCohesion=cfg["Cn_Pa"], shearCohesion=cfg["Cs_Pa"],
        isCohesive=True, fragile=True, momentRotationLaw=False))
    free, fixed, moving = [], [], []
    for line in open(spec_path):
        if line.startswith("#") or not line.strip():
            continue
        x, y, z, r, tag = line.split(",")
        tag = int(tag)
        bid = O.bodies.append(sphere((float(x), float(y), float(z)), float(r), material=mat, fixed=(tag != 0)))
        if tag == 0:
            O.bodies[bid].state.blockedDOFs = "" if cfg.get("rotations", False) else "XYZ"
            free.append(bid)
        elif tag in (1, 3):
            fixed.append(bid)
        else:
            moving.append(bid)
    return free, fixed, moving


def past_the_peak(cfg, res, it, travel, force, broken):
    """gmdem's stop rule (engine/protocol/loading.cpp): bonds broke, the force fell below stop_force_fraction
    of the peak after it, and the boundary moved 1 % of the travel limit past it."""
    return (res["peak_force_N"] > 0 and broken > 0 and it > res["step_at_peak"]
            and force < cfg["stop_force_fraction"] * res["peak_force_N"]
            and travel > res["travel_at_peak_m"] + 0.01 * cfg["max_travel_m"])


def run_loading(cfg, res, law, bounders=(), ig2s=(), ip2s=(), law2s=()):
    """Runs the scene to cfg's max_steps (record() pauses it earlier): bonds made on the first step (detection
    factor 1.01 for that step only), the calling script's start() after the first force computation (it sets
    the boundary moving and kills the PyRunner labelled starter), its record() after each step. The extra
    functors serve the script's other shapes. Fills res's wall time, version and shear-kinematics flag."""
    bo1 = Bo1_Sphere_Aabb(aabbEnlargeFactor=1.01)
    ig2 = Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=1.01,
                                     avoidGranularRatcheting=cfg["avoid_granular_ratcheting"])
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([bo1] + list(bounders)),
        InteractionLoop([ig2] + list(ig2s),
                        [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False)]
                        + list(ip2s),
                        [law] + list(law2s)),
        PyRunner(command="start()", iterPeriod=1, initRun=True, label="starter"),
        NewtonIntegrator(damping=cfg["local_damping"]),
        PyRunner(command="record()", iterPeriod=1, initRun=True),
    ]
    O.dt = cfg["dt_s"]
    t0 = time.time()
    O.run(1, True)
    bo1.aabbEnlargeFactor = -1
    ig2.interactionDetectionFactor = 1
    O.run(cfg["max_steps"] - 1, True)
    res["wall_seconds"] = time.time() - t0
    res.setdefault("steps", O.iter)
    res["yade_version"] = yade.config.version
    res["avoid_granular_ratcheting"] = ig2.avoidGranularRatcheting
