// The anisotropic bond (engine/core/bond_law_anisotropic.hpp) on two bonded spheres: a bond along the machine
// direction has stiffness and strength 1 + a times the paper's, one across it 1 - a, one at angle theta
// 1 + a cos(2 theta); without a known direction, or through the thickness, the bond is the paper's. In the
// specimen form every bond of an MD test has 1 + a, of an XMD test 1 - a, whatever its own direction.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/core/bond_law_anisotropic.hpp"
#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

namespace {

constexpr double kR = 0.15e-3;

struct PullResult {
    double stiffness_N_m = 0;  // force / elongation along the bond after 20 steps
    double peak_N = 0;         // largest tension while intact
    double increment_N = 0;    // one step's force increment
    bool broke = false;
};

// Two spheres whose bond points along `dir`; B pulled along it at speed v until the bond breaks.
template <class Law>
PullResult pull_along(const Material& m, Vec3 dir, double v) {
    dir = dir / norm(dir);
    specimen::Specimen s;
    add_sphere(s, 0, 0, 0, kR, specimen::Tag::GripFixed);
    add_sphere(s, 2 * kR * dir.x, 2 * kR * dir.y, 2 * kR * dir.z, kR, specimen::Tag::GripMoving);
    add_bond(s, 0, 1);
    SimulationOptions o;
    o.local_damping = 0;
    SimulationImpl<Law, false> sim(m, s, o);
    sim.set_group_velocity(kMoving, dir * v);
    PullResult r;
    for (int i = 0; i < 5'000'000; ++i) {
        const double e = norm(sim.particles().position(1)) - 2 * kR;
        sim.step();
        if (sim.broken_bonds() > 0) {
            r.broke = true;
            break;
        }
        const double f = -dot(sim.group_force(kMoving), dir);
        if (i == 20) r.stiffness_N_m = f / e;
        r.peak_N = std::max(r.peak_N, f);
    }
    r.increment_N = r.stiffness_N_m * v * sim.dt();
    return r;
}

Material anisotropic_material(double a_stiffness, double a_strength, double md_rad) {
    Material m = paper_material();
    m.bond_law = "anisotropic";
    m.anisotropy_stiffness = a_stiffness;
    m.anisotropy_strength = a_strength;
    m.conditions.machine_direction_rad = md_rad;
    m.conditions.direction_known = true;
    m.conditions.pulled_along_x = true;  // a tensile test
    return m;
}

const double kKn = 3.0e9 * kR;          // eq. 6, equal spheres
const double kFnMax = 1.0e9 * kR * kR;  // Cn min(R)^2

}  // namespace

TEST(AnisotropicBond, MachineOverCrossDirectionStiffnessAndStrength) {
    const double as = 0.2, af = 0.15;
    // Specimen pulled along x; MD along x (an MD test) and MD along y (an XMD test): the same bond along x.
    const PullResult md = pull_along<AnisotropicBrittleLaw>(anisotropic_material(as, af, 0), {1, 0, 0}, 0.1);
    const PullResult xmd =
        pull_along<AnisotropicBrittleLaw>(anisotropic_material(as, af, std::numbers::pi / 2), {1, 0, 0}, 0.1);
    ASSERT_TRUE(md.broke && xmd.broke);
    EXPECT_NEAR(md.stiffness_N_m, kKn * (1 + as), 1e-9 * kKn);
    EXPECT_NEAR(xmd.stiffness_N_m, kKn * (1 - as), 1e-9 * kKn);
    EXPECT_NEAR(md.stiffness_N_m / xmd.stiffness_N_m, (1 + as) / (1 - as), 1e-9);  // 1.5
    EXPECT_NEAR(md.peak_N, kFnMax * (1 + af), 1.01 * md.increment_N);
    EXPECT_NEAR(xmd.peak_N, kFnMax * (1 - af), 1.01 * xmd.increment_N);
}

TEST(AnisotropicBond, InPlaneAngleGivesOnePlusACosTwoTheta) {
    const double as = 0.3;
    const Material m = anisotropic_material(as, 0, 0);
    for (double deg : {30.0, 45.0, 60.0, 120.0}) {
        const double th = deg * std::numbers::pi / 180;
        const PullResult r = pull_along<AnisotropicBrittleLaw>(m, {std::cos(th), std::sin(th), 0}, 0.1);
        EXPECT_NEAR(r.stiffness_N_m, kKn * (1 + as * std::cos(2 * th)), 1e-6 * kKn) << deg << " deg";
    }
    // A through-thickness bond is unscaled (the in-plane mean).
    const PullResult z = pull_along<AnisotropicBrittleLaw>(m, {0, 0, 1}, 0.1);
    EXPECT_NEAR(z.stiffness_N_m, kKn, 1e-6 * kKn);
}

TEST(AnisotropicBond, UnknownDirectionIsThePapersLaw) {
    Material m = anisotropic_material(0.3, 0.3, 0);
    m.conditions.direction_known = false;
    const auto base = CohesiveBrittleLaw<false>::constants(paper_material(), kR, kR, {1, 0, 0});
    EXPECT_TRUE(AnisotropicBrittleLaw::constants(m, kR, kR, {1, 0, 0}) == base);
    EXPECT_TRUE(AnisotropicBrittleLaw::constants(anisotropic_material(0.3, 0.3, 0), kR, kR, Vec3{}) == base);
}

TEST(AnisotropicBond, ComposesWithRateAndElastoplastic) {
    Material m = anisotropic_material(0.1, 0.2, 0);
    m.bond_law = "elastoplastic+rate-dependent+anisotropic";
    m.yield_fraction = 0.5;
    m.rate_exponent_strength = 0.05;
    m.conditions.physical_strain_rate_per_s = 10 * m.conditions.reference_strain_rate_per_s;
    const auto c = AnisotropicRateDependentElastoplasticLaw::constants(m, kR, kR, {1, 0, 0});
    const double fy = 0.5 * kFnMax * std::pow(10.0, 0.05) * 1.2;  // yield x rate factor x (1 + a_strength)
    EXPECT_NEAR(c.fy, fy, 1e-12 * fy);
    EXPECT_NEAR(c.kn, kKn * 1.1, 1e-9 * kKn);
}

TEST(AnisotropicBond, TheSpecimenFormScalesEveryBondOfATestByItsPullingAxis) {
    const double as = 0.2, af = 0.15;
    for (const auto& [md_rad, factor_s, factor_f] :
         {std::tuple{0.0, 1 + as, 1 + af}, std::tuple{std::numbers::pi / 2, 1 - as, 1 - af}}) {
        Material m = anisotropic_material(as, af, md_rad);
        m.anisotropy_form = AnisotropyForm::Specimen;
        // Bonds along the pull, across it, at 60 degrees and through the thickness: one factor for all.
        for (const Vec3 dir :
             {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.5, std::sqrt(3.0) / 2, 0}, Vec3{0, 0, 1}}) {
            const PullResult r = pull_along<AnisotropicBrittleLaw>(m, dir, 0.1);
            ASSERT_TRUE(r.broke);
            EXPECT_NEAR(r.stiffness_N_m, kKn * factor_s, 1e-6 * kKn) << md_rad << " rad, bond " << dir.y;
            EXPECT_NEAR(r.peak_N, kFnMax * factor_f, 1.01 * r.increment_N)
                << md_rad << " rad, bond " << dir.y;
        }
    }
    // Without a direction, or on a puncture disc (no pulling axis, whatever the direction): the paper's law.
    const auto paper = CohesiveBrittleLaw<false>::constants(paper_material(), kR, kR, {1, 0, 0});
    Material m = anisotropic_material(as, af, 0);
    m.anisotropy_form = AnisotropyForm::Specimen;
    m.conditions.direction_known = false;
    EXPECT_TRUE(AnisotropicBrittleLaw::constants(m, kR, kR, {1, 0, 0}) == paper);
    m.conditions.direction_known = true;
    m.conditions.pulled_along_x = false;
    EXPECT_TRUE(AnisotropicBrittleLaw::constants(m, kR, kR, {1, 0, 0}) == paper);
}
