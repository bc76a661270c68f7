# YADE side of the puncture cross-check: run by `yade -j 1 -n -x yade_disc.py CASE.json SPECIMEN.csv OUT.json`.
#
# The ASTM D4833 disc of SPECIMEN.csv (gmdem's spheres: free inside the opening, the clamp ring kinematic at
# rest; bonds found by setCohesionNow on the first step, as yade_strip.py) punctured by a flat-ended rod made
# of YADE facets: a cap whose probe_segments rim vertices lie on the rod's radius, cut into triangles as
# geom.facetCylinder's bottom cap does (probe_cap "fan", every triangle meeting at the centre) or between rim
# vertices only ("zigzag"); face starting at the sheet's top (max z + r, gmdem's start) and moving down at
# constant speed, imposed after the first force computation as gmdem does. No side facets unless probe_side:
# a side facet would double every contact on the rim edge (both facets' closest point is the same edge point);
# the centres that rise beside the rod, where gmdem's rod has a side, are counted below. The probe material is steel of CASE's
# probe_young_Pa and friction 0, so YADE's facet-sphere stiffness is 2 Ea (2r) E r / (Ea 2r + E r)
# (Ig2_Facet_Sphere_ScGeom gives the facet radius1 = 2r); the driver gives gmdem the same value as
# probe.stiffness_factor.
#
# Recorded like gmdem's loading loop (engine/protocol/loading.cpp): after each step the probe force is the z
# force the spheres put on the facets (from the positions at the start of the step), the travel is how far
# the face has moved; the peak is taken over every step; a curve point every record_every steps; the run
# stops as yade_strip.py's. At each recorded point also: the probe contacts, the force carried by second
# contacts (beyond each sphere's strongest facet contact: a sphere within reach of a shared edge or vertex
# touches two facets, which gmdem's one analytic rod cannot do), and the free centres above the face plane
# within the rod's radius plus r (contacts the missing side facets would have made).
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # yade -x: argv[0] is this script
from yade_sheet import load_sheet, past_the_peak, run_loading  # noqa: E402
from yade import geom  # noqa: E402

cfg = json.load(open(sys.argv[1]))
spec_path, out_path = sys.argv[2], sys.argv[3]

free, fixed, moving = load_sheet(cfg, spec_path)
top = max(O.bodies[b].state.pos[2] + O.bodies[b].shape.radius for b in free + fixed)
R = cfg["probe_radius_m"]
height = 2 * R
# probe_law "cohfrict" (default): a non-cohesive CohFrictMat under the bonds' Law2_ScGeom6D_CohFrictPhys_
# CohesionMoment, whose normal force keeps a plastic offset unp after a contact opens (Fn = Kn (un - unp));
# "cundall-strack": a FrictMat probe, FrictPhys under Law2_ScGeom_FrictPhys_CundallStrack (Fn = Kn un while
# un > 0, gmdem's penalty).
if cfg.get("probe_law", "cohfrict") == "cohfrict":
    steel = O.materials.append(CohFrictMat(young=cfg["probe_young_Pa"], poisson=cfg["alpha"], density=7850,
                                           frictionAngle=0, isCohesive=False, momentRotationLaw=False))
else:
    steel = O.materials.append(FrictMat(young=cfg["probe_young_Pa"], poisson=cfg["alpha"], density=7850,
                                        frictionAngle=0))
if cfg.get("probe_cap", "fan") == "fan":
    probe = O.bodies.append(geom.facetCylinder(center=(cfg["probe_axis_m"][0], cfg["probe_axis_m"][1], top + height / 2),
                                               radius=R, height=height, segmentsNumber=cfg["probe_segments"],
                                               wallMask=2, material=steel, fixed=True))
else:
    # "zigzag": the same rim polygon cut into triangles between rim vertices only, so that no vertex lies inside
    # the face (the fan's centre vertex belongs to every triangle: a sphere near it touches all of them).
    n = cfg["probe_segments"]
    rim = [Vector3(cfg["probe_axis_m"][0] + R * math.cos(2 * math.pi * k / n),
                   cfg["probe_axis_m"][1] + R * math.sin(2 * math.pi * k / n), top) for k in range(n)]
    lo, hi, tris = 0, n - 1, []
    while hi - lo >= 2:
        tris.append((rim[lo], rim[lo + 1], rim[hi]))
        lo += 1
        if hi - lo >= 2:
            tris.append((rim[lo], rim[hi - 1], rim[hi]))
            hi -= 1
    if cfg.get("probe_side", False):
        # the rod's side too, from the rim up (a diagnostic: a sphere on the rim edge then touches a cap and a
        # side facet at the same edge point, twice the force)
        up = [v + Vector3(0, 0, height) for v in rim]
        for k in range(n):
            j = (k + 1) % n
            tris += [(rim[k], rim[j], up[j]), (rim[k], up[j], up[k])]
    probe = O.bodies.append([utils.facet(t, material=steel, fixed=True) for t in tris])
probe_set = set(probe)
z0 = O.bodies[probe[0]].state.pos[2]
ax, ay = cfg["probe_axis_m"]
near_axis = [b for b in free if (O.bodies[b].state.pos[0] - ax) ** 2 + (O.bodies[b].state.pos[1] - ay) ** 2
             < (R + 1e-3) ** 2]  # the spheres that could rise beside the rod before the peak

res = {"peak_force_N": 0.0, "travel_at_peak_m": 0.0, "step_at_peak": 0, "curve": [], "stop_reason": "step limit",
       "curve_columns": ["step", "travel_m", "force_N", "broken_bonds", "kinetic_J", "elastic_J", "probe_contacts",
                         "excess_force_N", "centres_above_face"],
       "probe_facets": len(probe), "face_z0_m": top}
st = {"bonds": None, "stop": False}
law = Law2_ScGeom6D_CohFrictPhys_CohesionMoment()


def start():
    for bid in probe:
        O.bodies[bid].state.vel = Vector3(0, 0, -cfg["speed_m_s"])
    starter.dead = True


def probe_contacts():
    """Per sphere, the z forces its facet contacts put on the probe."""
    per = {}
    for fid in probe:
        for i in O.interactions.withBody(fid):
            if not i.isReal:
                continue
            sid = i.id2 if i.id1 == fid else i.id1
            fz = -(i.phys.normalForce + i.phys.shearForce)[2] if i.id1 == fid else (i.phys.normalForce + i.phys.shearForce)[2]
            per.setdefault(sid, []).append(fz)
    return per


def sphere_bonds_intact():
    return sum(1 for i in O.interactions if i.isReal and i.id1 not in probe_set and i.id2 not in probe_set
               and not i.phys.cohesionBroken)


def record():
    it = O.iter + 1  # steps done, this one included
    if st["bonds"] is None:
        st["bonds"] = sphere_bonds_intact()
        res["bonds"] = st["bonds"]
    force = sum(O.forces.f(f)[2] for f in probe)
    face = O.bodies[probe[0]].state.pos[2]  # the first facet is a cap facet, whose centroid lies in the face plane
    travel = z0 - face
    if force > res["peak_force_N"]:
        res["peak_force_N"], res["travel_at_peak_m"], res["step_at_peak"] = force, travel, it
    if it % cfg["record_every"] == 0:
        nb = st["bonds"] - sphere_bonds_intact()
        ke = kineticEnergy()
        ee = law.normElastEnergy() + law.shearElastEnergy()
        per = probe_contacts()
        excess = sum(sum(v) - max(v) for v in per.values() if len(v) > 1)
        above = 0
        for b in near_axis:
            p = O.bodies[b].state.pos
            dx, dy = p[0] - cfg["probe_axis_m"][0], p[1] - cfg["probe_axis_m"][1]
            if p[2] > face and dx * dx + dy * dy < (R + O.bodies[b].shape.radius) ** 2:
                above += 1
        res["curve"].append([it, travel, force, nb, ke, ee, sum(len(v) for v in per.values()), excess, above])
        if past_the_peak(cfg, res, it, travel, force, nb):
            res["stop_reason"] = "force dropped below %g of the peak" % cfg["stop_force_fraction"]
            st["stop"] = True
    if travel >= cfg["max_travel_m"]:
        res["stop_reason"] = "travel limit"
        st["stop"] = True
    if st["stop"]:
        res["broken_bonds"] = st["bonds"] - sphere_bonds_intact()
        res["steps"] = it
        O.pause()


run_loading(cfg, res, law, bounders=[Bo1_Facet_Aabb()], ig2s=[Ig2_Facet_Sphere_ScGeom6D()],
            ip2s=[Ip2_FrictMat_FrictMat_FrictPhys()], law2s=[Law2_ScGeom_FrictPhys_CundallStrack()])
res.setdefault("broken_bonds", st["bonds"] - sphere_bonds_intact())
res["particles"] = len(free) + len(fixed)
res["rotations"] = cfg.get("rotations", False)
json.dump(res, open(out_path, "w"))
