// Two bonded spheres: stiffness, strength and breakage of the paper's bond law (eqs. 2-11) against
// hand calculation, for both reference-area conventions.
#include <gtest/gtest.h>

#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

namespace {

constexpr double kR = 0.15e-3;  // 0.3 mm spheres

struct PullResult {
    double peak_force = 0;        // largest bond force seen while intact [N]
    double stretch_at_break = 0;  // B's displacement when the bond broke [m]
    double force_at_small = 0;    // force at a small displacement u_small
    double u_small = 0;
    bool broke = false;
};

// Moves B at constant velocity v (kinematic) and reads the force the bond exerts on B.
PullResult pull(const Material& m, Vec3 v, int max_steps) {
    specimen::Specimen s = two_spheres(kR);
    SimulationOptions o;
    o.local_damping = 0;
    PaperModel sim(m, s, o);
    sim.set_group_velocity(kFixed, Vec3{});
    sim.set_group_velocity(kMoving, v);
    PullResult r;
    const Vec3 start = sim.particles().position(1);
    for (int i = 0; i < max_steps; ++i) {
        sim.step();
        const Vec3 f = sim.group_force(kMoving);
        const double mag = norm(f);
        const Vec3 u = sim.particles().position(1) - start;
        if (sim.broken_bonds() > 0) {
            r.broke = true;
            r.stretch_at_break = norm(u);
            break;
        }
        r.peak_force = std::max(r.peak_force, mag);
        if (i == 20) {
            r.force_at_small = mag;
            r.u_small = norm(u);
        }
    }
    return r;
}

}  // namespace

TEST(TwoSpheres, NormalStiffnessIsEquationSix) {
    const Material m = paper_material();
    const double kn = 2 * m.particle_modulus_Pa * kR * 2 * m.particle_modulus_Pa * kR /
                      (2 * m.particle_modulus_Pa * kR + 2 * m.particle_modulus_Pa * kR);  // eq. 6
    const PullResult r = pull(m, {1e-3, 0, 0}, 50);
    // Force lags the displacement by one step (forces from x_n, position read after the update).
    const double dt = PaperModel(m, two_spheres(kR), {}).dt();
    const double u_force = r.u_small - 1e-3 * dt;
    EXPECT_NEAR(r.force_at_small / u_force, kn, 1e-9 * kn);
    EXPECT_DOUBLE_EQ(kn, m.particle_modulus_Pa * kR);  // E r for equal spheres (YADE's Kn)
}

TEST(TwoSpheres, BreaksInTensionAtCnTimesMinRadiusSquared) {
    Material m = paper_material();
    const double kn = m.particle_modulus_Pa * kR;
    const double fn_max = m.normal_cohesion_Pa * kR * kR;  // YADE: A = min(R)^2
    const double v = 0.1;
    const PullResult r = pull(m, {v, 0, 0}, 2'000'000);
    ASSERT_TRUE(r.broke);
    const double dt = PaperModel(m, two_spheres(kR), {}).dt();
    EXPECT_LE(r.peak_force, fn_max * (1 + 1e-12));
    EXPECT_GT(r.peak_force, fn_max - kn * v * dt * 1.01);  // within one step's increment
    EXPECT_NEAR(r.stretch_at_break, fn_max / kn, 2.01 * v * dt);
    // The notes' closed form: in pure tension a bond breaks at bond strain C / (2E) = 1/6 for Table 3.
    EXPECT_NEAR(r.stretch_at_break / (2 * kR), m.normal_cohesion_Pa / (2 * m.particle_modulus_Pa), 1e-3);
}

TEST(TwoSpheres, PaperAreaConventionIsPiTimesStronger) {
    Material m = paper_material();
    m.normal_cohesion_Pa = 1e8;
    m.adhesion_area = AdhesionArea::Paper;
    const double fn_max =
        m.normal_cohesion_Pa * std::numbers::pi * kR * kR;  // A = pi Rc^2 (text under eq. 11)
    const double kn = m.particle_modulus_Pa * kR;
    const double v = 0.1;
    const PullResult r = pull(m, {v, 0, 0}, 2'000'000);
    ASSERT_TRUE(r.broke);
    const double dt = PaperModel(m, two_spheres(kR), {}).dt();
    EXPECT_LE(r.peak_force, fn_max * (1 + 1e-12));
    EXPECT_GT(r.peak_force, fn_max - kn * v * dt * 1.01);
}

TEST(TwoSpheres, ShearStiffnessIsAlphaKnAndBreaksAtCsA) {
    Material m = paper_material();
    m.shear_cohesion_Pa = 1e6;    // small strength: the pair rotates little before breaking
    m.normal_cohesion_Pa = 1e12;  // tension never governs
    const double kn = m.particle_modulus_Pa * kR, ks = m.stiffness_ratio * kn;
    const double fs_max = m.shear_cohesion_Pa * kR * kR;
    const double v = 1e-3;
    const PullResult r = pull(m, {0, v, 0}, 2'000'000);
    ASSERT_TRUE(r.broke);
    const double dt = PaperModel(m, two_spheres(kR), {}).dt();
    EXPECT_NEAR(r.force_at_small / (r.u_small - v * dt), ks, 1e-6 * ks);
    EXPECT_LE(r.peak_force, fs_max * (1 + 1e-6));
    EXPECT_NEAR(r.stretch_at_break, fs_max / ks, 0.01 * fs_max / ks);
}

TEST(TwoSpheres, FrictionRaisesShearStrengthUnderCompression) {
    // eq. 11: Fs <= Fn tan(phi) + Cs A. Compress first, then shear: the break happens later by Fn tan(phi) /
    // Ks.
    Material m = paper_material();
    m.shear_cohesion_Pa = 1e6;
    m.normal_cohesion_Pa = 1e12;
    m.friction_angle_rad = std::atan(0.5);
    specimen::Specimen s = two_spheres(kR);
    s.x[1] -= 1e-6;  // pre-compressed by 1 um
    SimulationOptions o;
    o.local_damping = 0;
    PaperModel sim(m, s, o);
    sim.set_group_velocity(kMoving, {0, 1e-3, 0});
    const double kn = m.particle_modulus_Pa * kR, ks = 0.3 * kn;
    const double fn = kn * 1e-6;
    double last = 0;
    for (int i = 0; i < 2'000'000 && sim.broken_bonds() == 0; ++i) {
        sim.step();
        if (sim.broken_bonds() == 0) last = std::abs(sim.group_force(kMoving).y);
    }
    ASSERT_EQ(sim.broken_bonds(), 1u);
    EXPECT_NEAR(last, m.shear_cohesion_Pa * kR * kR + fn * 0.5, 0.02 * (fn * 0.5));
    (void)ks;
}

TEST(TwoSpheres, BrokenBondOnlyPushes) {
    // After breaking, the pair interacts by elastic compression alone (phi = 0): no tension, no shear.
    Material m = paper_material();
    specimen::Specimen s = two_spheres(kR);
    SimulationOptions o;
    o.local_damping = 0;
    PaperModel sim(m, s, o);
    sim.set_group_velocity(kMoving, {1.0, 0, 0});
    while (sim.broken_bonds() == 0) sim.step();
    sim.step();
    EXPECT_EQ(norm(sim.group_force(kMoving)), 0.0);
    // Drive B back into A: repulsion k_n * overlap, no attraction.
    sim.set_group_velocity(kMoving, {-1.0, 0, 0});
    double max_push = 0;
    for (int i = 0; i < 200000; ++i) {
        sim.step();
        const double fx = sim.group_force(kMoving).x;
        EXPECT_GE(fx, 0.0);  // force on B points away from A (+x) or is zero
        max_push = std::max(max_push, fx);
        if (sim.particles().x[1] < 2 * kR - 1e-6) break;
    }
    EXPECT_GT(max_push, 0.0);
}

namespace {

// Shear stiffness of a bond stretched to |d| = 2R + stretch: dFs / d(tangential displacement).
double stretched_shear_stiffness(bool avoid_granular_ratcheting, double stretch_m, double& dist_m) {
    Material m = paper_material();
    m.normal_cohesion_Pa = m.shear_cohesion_Pa = 1e12;  // nothing breaks
    m.avoid_granular_ratcheting = avoid_granular_ratcheting;
    SimulationOptions o;
    o.local_damping = 0;
    PaperModel sim(m, two_spheres(kR), o);
    sim.set_group_velocity(kFixed, Vec3{});
    const double v_n = 1.0;
    sim.set_group_velocity(kMoving, {v_n, 0, 0});
    const int stretch_steps = static_cast<int>(stretch_m / (v_n * sim.dt()));
    for (int i = 0; i < stretch_steps; ++i) sim.step();
    const double v_t = 1e-2;
    sim.set_group_velocity(kMoving, {0, v_t, 0});
    for (int i = 0; i < 5; ++i) sim.step();  // the velocity change reaches the bond one step later
    const double y0 = sim.particles().position(1).y, fs0 = sim.bond_forces().shear_N[0];
    for (int i = 0; i < 20; ++i) sim.step();
    const double y1 = sim.particles().position(1).y, fs1 = sim.bond_forces().shear_N[0];
    dist_m = norm(sim.particles().position(1) - sim.particles().position(0));
    return (fs1 - fs0) / (y1 - y0);
}

}  // namespace

TEST(TwoSpheres, ShearIncrementOfAStretchedBondIsScaledByRadiiOverDistanceAsYade) {
    // YADE 2023.02a ScGeom::getIncidentVel, avoidGranularRatcheting (default): the translational relative
    // velocity is multiplied by (rA + rB) / |d|, so a bond stretched 5 % is 1/1.05 as stiff in shear.
    const Material m = paper_material();
    const double ks = m.stiffness_ratio * m.particle_modulus_Pa * kR;
    double dist_on = 0, dist_off = 0;
    const double k_on = stretched_shear_stiffness(true, 0.05 * 2 * kR, dist_on);
    const double k_off = stretched_shear_stiffness(false, 0.05 * 2 * kR, dist_off);
    ASSERT_NEAR(dist_on / (2 * kR), 1.05, 0.002);
    EXPECT_NEAR(k_on, ks * (2 * kR) / dist_on, 1e-5 * ks);
    EXPECT_NEAR(k_off, ks, 1e-5 * ks);  // contact-point kinematics: no scaling
}
