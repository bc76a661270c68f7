# YADE side of the two-sphere cross-checks: `yade -j 1 -n -x yade_pair.py CASES.json OUT.json`.
# CASES.json is a list of cases; OUT.json gets one record per case, in the same order.
#
# Two bonded spheres of radius r: A fixed, B driven kinematically at a constant velocity (tension: along the
# bond axis +x; shear: across it, +y), with YADE 2023.02a's CohFrictMat / Ip2_CohFrictMat_CohFrictMat_CohFrictPhys
# / Law2_ScGeom6D_CohFrictPhys_CohesionMoment, fragile bonds, rotations blocked. Both spheres are kinematic
# (blockedDOFs xyzXYZ), so damping plays no part. The time step is the one gmdem used (given per case).
#
# What each option does (YADE's source, pkg/dem/CohesiveFrictionalContactLaw.cpp and ScGeom.cpp):
#   - Ip2: Kn = 2 Ea Ra Eb Rb / (Ea Ra + Eb Rb) (= E r for equal spheres); Ks is the same expression with
#     E nu, so CohFrictMat.poisson is the ratio alpha = Ks/Kn; normalAdhesion = Cn min(R)^2 and
#     shearAdhesion = Cs min(R)^2 (no pi).
#   - setCohesionNow=True bonds every interaction present in the iteration it is first used and then switches
#     itself off; setCohesionOnNewContacts=False: contacts made later are frictional only.
#   - fragile=True (the CohFrictMat default): exceeding Cn A in tension or Fn tan(phi) + Cs A in shear breaks
#     the bond for good; the interaction is erased when the spheres are apart.
#   - interactionDetectionFactor / aabbEnlargeFactor 1.01 in the first step only, so touching spheres
#     (distance 2r up to round-off) are found; then back to 1 (the usual YADE recipe).
#   - Ig2_Sphere_Sphere_ScGeom6D.avoidGranularRatcheting (default True): the translational part of the
#     relative velocity, hence every shear increment, is multiplied by (rA + rB) / (rA + rB - un) = 2r/|d|
#     for equal spheres. The case's "avoid_granular_ratcheting" sets it (the driver runs both values).
#
# B's velocity is imposed after the first force computation (a PyRunner between InteractionLoop and
# NewtonIntegrator at iteration 0), as gmdem's kinematic groups do: setting state.vel before O.run would make
# the first shear increment v dt while the spheres have not moved yet. A second PyRunner at the same place
# reads, every step, B's displacement (the positions the forces were just computed from) and the bond forces.
import json
import math
import sys

cases = json.load(open(sys.argv[1]))
results = []


def run_case(cfg):
    O.reset()
    r = cfg["radius_m"]
    mat = O.materials.append(CohFrictMat(
        young=cfg["E_Pa"], poisson=cfg["alpha"], density=cfg["density_kg_m3"],
        frictionAngle=math.radians(cfg["friction_angle_deg"]),
        normalCohesion=cfg["Cn_Pa"], shearCohesion=cfg["Cs_Pa"],
        isCohesive=True, fragile=True, momentRotationLaw=False))
    a = O.bodies.append(sphere((0, 0, 0), r, material=mat, fixed=True))
    b = O.bodies.append(sphere((2 * r - cfg.get("precompression_m", 0.0), 0, 0), r, material=mat, fixed=True))
    b0 = Vector3(O.bodies[b].state.pos)
    rec = {"broke": False, "peak_fn_tension": 0.0, "peak_fs": 0.0, "peak_f_on_b": 0.0, "steps": 0}
    g = globals()

    def start():
        O.bodies[b].state.vel = Vector3(*cfg["velocity_m_s"])
        starter.dead = True

    def record():
        it = O.iter
        u = O.bodies[b].state.pos - b0
        intact = (O.interactions.has(a, b) and O.interactions[a, b].isReal
                  and not O.interactions[a, b].phys.cohesionBroken)
        if not intact:
            rec["broke"] = True
            rec["u_at_break"] = [u[0], u[1], u[2]]
            rec["steps"] = it + 1
            O.pause()
            return
        i = O.interactions[a, b]
        fb = O.forces.f(b)
        fn = i.phys.normalForce.dot(i.geom.normal)  # > 0 in compression
        fs = i.phys.shearForce.norm()
        rec["peak_fn_tension"] = max(rec["peak_fn_tension"], -fn)
        rec["peak_fs"] = max(rec["peak_fs"], fs)
        rec["peak_f_on_b"] = max(rec["peak_f_on_b"], fb.norm())
        rec["last_intact_fs"], rec["last_intact_fn"] = fs, fn
        rec["steps"] = it + 1
        if it == 0:
            rec["kn"], rec["ks"] = i.phys.kn, i.phys.ks
            rec["normal_adhesion"], rec["shear_adhesion"] = i.phys.normalAdhesion, i.phys.shearAdhesion
            rec["fn_initial"] = fn
        if it == cfg["small_step"]:
            rec["u_small"] = [u[0], u[1], u[2]]
            rec["f_small"] = [fb[0], fb[1], fb[2]]
            rec["fn_small"], rec["fs_small"] = fn, fs

    g["start"], g["record"] = start, record
    bo1 = Bo1_Sphere_Aabb(aabbEnlargeFactor=1.01)
    ig2 = Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=1.01,
                                     avoidGranularRatcheting=cfg["avoid_granular_ratcheting"])
    starter = PyRunner(command="start()", iterPeriod=1, initRun=True)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([bo1]),
        InteractionLoop([ig2], [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False)],
                        [Law2_ScGeom6D_CohFrictPhys_CohesionMoment()]),
        starter,
        PyRunner(command="record()", iterPeriod=1, initRun=True),
        NewtonIntegrator(damping=0.0),
    ]
    O.dt = cfg["dt_s"]
    O.run(1, True)
    bo1.aabbEnlargeFactor = -1
    ig2.interactionDetectionFactor = 1
    if not rec["broke"]:
        O.run(cfg["max_steps"] - 1, True)
    rec["avoid_granular_ratcheting"] = ig2.avoidGranularRatcheting
    rec["yade_version"] = yade.config.version
    return rec


for c in cases:
    results.append(run_case(c))
json.dump(results, open(sys.argv[2], "w"), indent=1)
