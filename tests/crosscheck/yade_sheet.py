# The bonded sheet both YADE scripts build (yade_strip.py, yade_speed.py): CohFrictMat with fragile bonds and
# CASE's Table 3 values, and gmdem's spheres from SPECIMEN.csv (x, y, z, radius, tag: 0 free, 1 fixed grip,
# 2 moving grip, 3 clamped disc ring). Grip spheres are kinematic; free spheres have their rotations blocked (the paper's setting,
# gmdem's rotations: false) unless CASE has "rotations": true (YADE's default for spheres; gmdem's rotations:
# true with moment_transfer: false, since momentRotationLaw is off).
import math

from yade import O
from yade.utils import sphere
from yade.wrapper import CohFrictMat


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
