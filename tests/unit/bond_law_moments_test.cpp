// Two bonded spheres carrying moments (CohesiveBrittleLaw<true>, eqs. 7-9): the law driven by prescribed
// spins and positions, against the hand calculation of the incremental moments, their strengths, and a rigid
// rotation of the pair, which must turn the moment with the pair and load nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

namespace {

using Law = CohesiveBrittleLaw<true>;
constexpr double kR = 0.15e-3;  // 0.3 mm spheres
constexpr double kDt = 1e-8;    // [s]

Material moment_material(double beta_r, double beta_tw) {
    Material m = paper_material();
    m.moment_transfer = true;
    m.rotations = true;
    m.rolling_stiffness_beta = beta_r;
    m.twisting_stiffness_beta = beta_tw;
    return m;
}

// A at the origin, B at 2r along x, at rest; B spins at w, A does not.
PairKinematics spinning_b(const Vec3& w) {
    PairKinematics k;
    k.d = {2 * kR, 0, 0};
    k.ra = k.rb = kR;
    k.wb = w;
    return k;
}

// Steps the law until the bond breaks or `steps` have run; the number of steps taken.
int run(const Law::Constants& c, Law::State& s, const PairKinematics& k, int steps, Law::Output& last) {
    for (int i = 0; i < steps; ++i) {
        last = Law::compute<true>(c, s, k, kDt);
        if (last.broke_now) return i + 1;
    }
    return steps;
}

}  // namespace

TEST(BondMoments, BendingMomentIsMinusKrTimesTheBendingAngle) {
    const Material m = moment_material(0.5, 0.25);
    const Law::Constants c = Law::constants(m, kR, kR, {1, 0, 0});
    const double ks = m.stiffness_ratio * m.particle_modulus_Pa * kR;
    EXPECT_DOUBLE_EQ(c.kr, 0.5 * kR * kR * ks);  // eq. 9
    const double w = 2.0;                        // rad/s about y, across the bond
    Law::State s;
    Law::Output out;
    const int n = 1000;
    ASSERT_EQ(run(c, s, spinning_b({0, w, 0}), n, out), n);
    const double angle = w * kDt * n;
    EXPECT_NEAR(out.moment_on_b.y, -c.kr * angle, 1e-12 * c.kr * angle);
    EXPECT_NEAR(out.moment_on_b.x, 0, 1e-15 * c.kr * angle);  // no twist
    EXPECT_NEAR(out.moment_on_b.z, 0, 1e-15 * c.kr * angle);
}

TEST(BondMoments, TwistingMomentIsMinusKtwTimesTheTwistAngle) {
    const Material m = moment_material(0.5, 0.25);
    const Law::Constants c = Law::constants(m, kR, kR, {1, 0, 0});
    EXPECT_DOUBLE_EQ(c.ktw, 0.25 * kR * kR * m.stiffness_ratio * m.particle_modulus_Pa * kR);
    const double w = 2.0;  // rad/s about x, the bond's axis
    Law::State s;
    Law::Output out;
    const int n = 1000;
    ASSERT_EQ(run(c, s, spinning_b({w, 0, 0}), n, out), n);
    const double angle = w * kDt * n;
    EXPECT_NEAR(out.moment_on_b.x, -c.ktw * angle, 1e-9 * c.ktw * angle);
    EXPECT_NEAR(std::hypot(out.moment_on_b.y, out.moment_on_b.z), 0, 1e-12 * c.ktw * angle);
}

TEST(BondMoments, AnObliqueSpinSplitsIntoBendingAndTwistWithTheirOwnStiffnesses) {
    const Material m = moment_material(0.5, 0.125);  // Kr = 4 Ktw: the moment leans off the spin axis
    const Law::Constants c = Law::constants(m, kR, kR, {1, 0, 0});
    const Vec3 w{1.0, 3.0, -2.0};
    Law::State s;
    Law::Output out;
    const int n = 500;
    ASSERT_EQ(run(c, s, spinning_b(w), n, out), n);
    const double t = kDt * n;
    const Vec3& mo = out.moment_on_b;
    EXPECT_NEAR(mo.x, -c.ktw * w.x * t, 1e-9 * c.ktw * w.x * t);  // twist: along the bond
    const double bend = c.kr * std::hypot(w.y, w.z) * t;
    EXPECT_NEAR(std::hypot(mo.y, mo.z), bend, 1e-9 * bend);
    // The bending part turns with the tangent plane, which spins at half B's spin about the bond: by at most
    // 0.5 w_x t (2.5e-6 rad) off the bending spin.
    const double off = std::abs(mo.y * w.z - mo.z * w.y) / (std::hypot(mo.y, mo.z) * std::hypot(w.y, w.z));
    EXPECT_LT(off, 0.5 * w.x * t);
    EXPECT_LT(mo.y * w.y + mo.z * w.z, 0);  // against the spin
}

TEST(BondMoments, BreaksInBendingAtAQuarterRadiusTimesCnA) {
    const Material m = moment_material(0.5, 0.5);
    const Law::Constants c = Law::constants(m, kR, kR, {1, 0, 0});
    const double mr_max = 0.25 * kR * m.normal_cohesion_Pa * kR * kR;  // YADE 2023: (r/4) Cn A, A = r^2
    EXPECT_DOUBLE_EQ(c.mr_max, mr_max);
    // The contact point's motion shears the bond too: at the bending strength its shear force is
    // (2 / r) (r / 4) Cn A = Cn A / 2, below Cs A, whatever the spin.
    const double w = 500.0;
    const double per_step = c.kr * w * kDt;
    Law::State s;
    Law::Output out;
    const int n = run(c, s, spinning_b({0, 0, w}), 100'000'000, out);
    ASSERT_TRUE(out.broke_now);
    EXPECT_GT(n * per_step, mr_max);
    EXPECT_LE((n - 1) * per_step, mr_max * (1 + 1e-9));
    EXPECT_LT(std::sqrt(norm2(s.shear_force)), c.fs_max);  // it was the moment, not the shear
}

TEST(BondMoments, BreaksInTwistAtHalfARadiusTimesCsA) {
    const Material m = moment_material(0.5, 0.5);
    const Law::Constants c = Law::constants(m, kR, kR, {1, 0, 0});
    const double mt_max = 0.5 * kR * m.shear_cohesion_Pa * kR * kR;  // YADE 2023: (r/2) Cs A
    EXPECT_DOUBLE_EQ(c.mt_max, mt_max);
    const double w = 500.0;
    const double per_step = c.ktw * w * kDt;
    Law::State s;
    Law::Output out;
    const int n = run(c, s, spinning_b({w, 0, 0}), 100'000'000, out);
    ASSERT_TRUE(out.broke_now);
    EXPECT_NEAR(n * per_step, mt_max, 1.01 * per_step);
    EXPECT_NE(s.status, BondStatus::Bonded);
    EXPECT_EQ(norm2(s.moment), 0.0);  // a broken bond carries no moment
}

TEST(BondMoments, ARigidRotationOfThePairTurnsTheMomentAndLoadsNothing) {
    const Material m = moment_material(0.5, 0.25);
    const Law::Constants c = Law::constants(m, kR, kR, {1, 0, 0});
    // A bending moment along y on a bond along x; then the pair turns as one body about z by 60 degrees.
    Law::State s;
    const double m0 = 0.3 * c.mr_max;
    s.moment = {0, m0, 0};
    const double omega = 1e4, phi = std::numbers::pi / 3;  // [rad/s], [rad]
    const int n = static_cast<int>(std::lround(phi / (omega * kDt)));
    auto d_at = [&](int i) {
        const double a = omega * kDt * i;
        return Vec3{2 * kR * std::cos(a), 2 * kR * std::sin(a), 0};
    };
    Law::Output out;
    for (int i = 1; i <= n; ++i) {
        PairKinematics k;
        k.d = d_at(i);
        k.dv = (d_at(i) - d_at(i - 1)) * (1.0 / kDt);  // the leapfrog step that moved B
        k.ra = k.rb = kR;
        k.wa = k.wb = {0, 0, omega};
        out = Law::compute<true>(c, s, k, kDt);
        ASSERT_FALSE(out.broke_now);
    }
    const double a = omega * kDt * n;
    const Vec3 turned{-m0 * std::sin(a), m0 * std::cos(a), 0};  // y turned about z by a
    // The incremental turn is first order in the step's angle (1e-4 rad): the error grows as angle x step.
    EXPECT_LT(norm(out.moment_on_b - turned), 1e-3 * m0);
    const Vec3 nrm = d_at(n) * (1.0 / norm(d_at(n)));
    EXPECT_LT(std::abs(Law::twist_of(s.moment, nrm)), 1e-3 * m0);  // still all bending
    // Rigid motion shears nothing but the chord-against-arc error of the steps, second order in their angle.
    EXPECT_LT(std::sqrt(norm2(s.shear_force)), 1e-4 * c.fs_max);
}
