// FIRE relaxation (engine/protocol/fire_relaxation.hpp) against the analytic static equilibrium of small
// bonded chains under a prescribed end displacement: springs in series share the stretch evenly, and a
// transverse end offset is carried by the two shear springs of the middle sphere (each Ks * offset / 2).
// The second case checks that FIRE's velocity changes keep the incremental shear history (eq. 3) consistent.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "engine/protocol/fire_relaxation.hpp"
#include "engine/protocol/tensile.hpp"
#include "engine/specimen/build.hpp"
#include "physics_fixtures.hpp"

using namespace gmdem;
using gmdem::testing::add_bond;
using gmdem::testing::add_sphere;
using gmdem::testing::paper_material;

namespace {

constexpr double kR = 0.15e-3;

// n spheres along x: the first fixed, the last moving, bonded in a chain.
specimen::Specimen chain(int n) {
    specimen::Specimen s;
    for (int i = 0; i < n; ++i) {
        const auto tag = i == 0 ? specimen::Tag::GripFixed
                                : (i == n - 1 ? specimen::Tag::GripMoving : specimen::Tag::Free);
        add_sphere(s, 2 * kR * i, 0, 0, kR, tag);
    }
    for (int i = 0; i + 1 < n; ++i)
        add_bond(s, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1));
    s.gauge_length = 2 * kR * (n - 1);
    return s;
}

// Moves the moving group by (dx, dy) at once (the free spheres stay), then relaxes with the 2-norm rule at
// `tolerance` of the grip force and, when sphere_tolerance > 0, every sphere's force below sphere_tolerance x
// the weakest bond's strength.
protocol::FireResult pull_and_relax(Simulation& sim, double dx, double dy, double tolerance,
                                    double sphere_tolerance = 0) {
    const Vec3 v{dx / sim.dt(), dy / sim.dt(), 0};
    sim.set_group_velocity(kMoving, v);
    sim.step();
    sim.set_group_velocity(kMoving, Vec3{});
    protocol::FireOptions o;
    o.force_tolerance = tolerance;
    o.sphere_force_tolerance = sphere_tolerance;
    o.max_iterations = 200'000;
    std::function<double()> sphere_scale;
    if (sphere_tolerance > 0) sphere_scale = [&] { return sim.weakest_bond_strength_N(); };
    return protocol::fire_relax(
        sim, o, [&] { return std::abs(sim.group_force(kMoving).x) + std::abs(sim.group_force(kMoving).y); },
        nullptr, {}, sphere_scale);
}

}  // namespace

TEST(FireRelaxation, ChainUnderEndDisplacementStretchesEvenly) {
    const int n = 12;
    const Material m = paper_material();
    const auto s = chain(n);
    SimulationOptions so;
    so.timestep_safety = 0.5;
    gmdem::testing::PaperModel sim(m, s, so);
    const double pull = 2e-6;  // 0.7 % of a diameter per bond / 11 bonds: far below the strength
    const auto fr = pull_and_relax(sim, pull, 0, 1e-8);
    ASSERT_TRUE(fr.converged) << fr.iterations << " iterations, residual " << fr.residual_N;
    const Particles& p = sim.particles();
    const double kn = m.particle_modulus_Pa * kR;  // eq. 6, equal radii: 2 E r * 2 E r / (4 E r)
    for (int i = 1; i + 1 < n; ++i)
        EXPECT_NEAR(p.x[i] - p.x0[i], pull * i / (n - 1), 1e-6 * pull) << "sphere " << i;
    // The machine holds the grip with Kn * pull / (n - 1) (springs in series).
    EXPECT_NEAR(-sim.group_force(kMoving).x, kn * pull / (n - 1), 1e-5 * kn * pull / (n - 1));
    EXPECT_NEAR(sim.group_force(kFixed).x, kn * pull / (n - 1), 1e-5 * kn * pull / (n - 1));
    EXPECT_LT(sim.kinetic_energy(), 1e-12 * sim.elastic_energy());  // at rest
    EXPECT_LT(fr.iterations, 5'000u);
}

TEST(FireRelaxation, TransverseOffsetIsSharedByTheShearSprings) {
    const Material m = paper_material();
    const auto s = chain(3);  // fixed - free - moving
    SimulationOptions so;
    so.timestep_safety = 0.5;
    gmdem::testing::PaperModel sim(m, s, so);
    const double offset = 1e-3 * kR;
    const auto fr = pull_and_relax(sim, 0, offset, 1e-9);
    ASSERT_TRUE(fr.converged) << fr.iterations << " iterations, residual " << fr.residual_N;
    const double ks = m.stiffness_ratio * m.particle_modulus_Pa * kR;
    EXPECT_NEAR(sim.particles().y[1], 0.5 * offset, 1e-4 * offset);
    // Each bond is sheared by offset / 2: the grip carries Ks offset / 2 (normal-force terms are
    // ~(offset/r)^2).
    EXPECT_NEAR(-sim.group_force(kMoving).y, 0.5 * ks * offset, 1e-3 * 0.5 * ks * offset);
}

TEST(FireRelaxation, DisplacingWithTheBoundaryKeepsTheShearHistory) {
    // The predictor path: the free sphere and the grip move together in chunks (displace_with_boundary).
    // Moving the middle sphere by the exact answer (offset / 2) leaves nothing to relax.
    const Material m = paper_material();
    auto s = chain(3);
    SimulationOptions so;
    so.timestep_safety = 0.5;
    gmdem::testing::PaperModel sim(m, s, so);
    struct Sideways final : protocol::LoadingDriver {
        void start(Simulation&) override {}
        void set_speed(Simulation& sim, double v) override { sim.set_group_velocity(kMoving, Vec3{0, v, 0}); }
        double travel(const Simulation& sim) const override { return sim.particles().y[2]; }
        double force(const Simulation& sim) const override { return -sim.group_force(kMoving).y; }
    } driver;
    const double offset = 1e-3 * kR;
    std::vector<double> d(9, 0.0);
    d[3 * 1 + 1] = 0.5 * offset;
    const auto steps = protocol::displace_with_boundary(sim, driver, d, offset, 0.1 * offset);
    EXPECT_EQ(steps, 10u);
    sim.step();  // forces at the final positions
    protocol::halt_free_spheres(sim);
    const double ks = m.stiffness_ratio * m.particle_modulus_Pa * kR;
    EXPECT_NEAR(sim.particles().y[1], 0.5 * offset, 1e-9 * offset);
    EXPECT_NEAR(sim.particles().y[2], offset, 1e-9 * offset);
    EXPECT_NEAR(driver.force(sim), 0.5 * ks * offset, 1e-3 * 0.5 * ks * offset);
    EXPECT_LT(protocol::residual_force_N(sim), 1e-3 * 0.5 * ks * offset);
}

namespace {

double worst_stretch_error(const Simulation& sim, int n, double pull) {
    double worst = 0;
    for (int i = 1; i + 1 < n; ++i)
        worst = std::max(worst, std::abs(sim.particles().x[i] - sim.particles().x0[i] - pull * i / (n - 1)));
    return worst / pull;
}

}  // namespace

TEST(FireRelaxation, PerSphereBoundHoldsWhereTheTwoNormRuleIsLoose) {
    // A 40-sphere chain stretched by 2 um: at 10 % of the grip force (2-norm) FIRE stops well away from the
    // even stretch; with every sphere's force below 1e-7 of the bond strength (Cn A) it reaches it.
    const int n = 40;
    const Material m = paper_material();
    SimulationOptions so;
    so.timestep_safety = 0.5;
    const double pull = 2e-6;
    gmdem::testing::PaperModel loose_sim(m, chain(n), so);
    const auto loose = pull_and_relax(loose_sim, pull, 0, 0.1);
    ASSERT_TRUE(loose.converged);
    gmdem::testing::PaperModel tight_sim(m, chain(n), so);
    const auto tight = pull_and_relax(tight_sim, pull, 0, 0.1, 1e-7);
    ASSERT_TRUE(tight.converged) << tight.iterations << " iterations, largest force "
                                 << tight.max_sphere_force_N;
    const double strength_N = m.normal_cohesion_Pa * kR * kR;  // eq. 10, A = min(R)^2
    EXPECT_NEAR(tight_sim.weakest_bond_strength_N(), std::min(strength_N, m.shear_cohesion_Pa * kR * kR),
                1e-9 * strength_N);
    EXPECT_LE(tight.max_sphere_force_N, 1e-7 * tight_sim.weakest_bond_strength_N());
    EXPECT_GT(loose.max_sphere_force_N, 1e-7 * loose_sim.weakest_bond_strength_N());
    EXPECT_LT(worst_stretch_error(tight_sim, n, pull), 1e-4);
    EXPECT_GT(worst_stretch_error(loose_sim, n, pull), 1e-3) << "the loose rule alone should stop early";
    EXPECT_GT(tight.iterations, loose.iterations);
}

TEST(FireRelaxation, LargeSheetRelaxesBitIdenticallyOnOneAndTwoThreads) {
    // From kParallelFromSpheres on, FIRE's loops run on the step's threads, summing in fixed blocks.
    auto run = [](int threads) {
        omp_set_num_threads(threads);
        nlohmann::json sj = {
            {"shape", "rectangle"}, {"width_mm", 46}, {"length_mm", 88}, {"grip_length_mm", 2}};
        const specimen::Specimen s = specimen::build_specimen("tensile", sj);
        EXPECT_GE(s.size(), 50'000u) << "too small for FIRE's parallel loops";
        gmdem::testing::PaperModel sim(paper_material(), s, SimulationOptions{});
        sim.set_group_velocity(kMoving, Vec3{1e-5 / sim.dt(), 0, 0});
        sim.step();
        sim.set_group_velocity(kMoving, Vec3{});
        protocol::FireOptions o;
        o.force_tolerance = 1e-12;  // not reached: all 300 iterations run
        o.max_iterations = 300;
        const auto fr = protocol::fire_relax(
            sim, o, [&] { return std::abs(sim.group_force(kMoving).x); }, nullptr, {},
            [&] { return sim.weakest_bond_strength_N(); });
        std::vector<double> out(sim.particles().x);
        out.insert(out.end(), sim.particles().y.begin(), sim.particles().y.end());
        out.push_back(fr.residual_N);
        out.push_back(fr.max_sphere_force_N);
        out.push_back(sim.dt());
        return out;
    };
    const auto a = run(1), b = run(2);
    ASSERT_EQ(a.size(), b.size());
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < a.size(); ++i) mismatches += a[i] != b[i];
    EXPECT_EQ(mismatches, 0u);
}
