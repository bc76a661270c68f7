// FIRE relaxation (engine/protocol/fire_relaxation.hpp) against the analytic static equilibrium of small
// bonded chains under a prescribed end displacement: springs in series share the stretch evenly, and a
// transverse end offset is carried by the two shear springs of the middle sphere (each Ks * offset / 2).
// The second case checks that FIRE's velocity changes keep the incremental shear history (eq. 3) consistent.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/protocol/fire_relaxation.hpp"
#include "engine/protocol/tensile.hpp"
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

// Moves the moving group by (dx, dy) at once (the free spheres stay), then relaxes.
protocol::FireResult pull_and_relax(Simulation& sim, double dx, double dy, double tolerance) {
    const Vec3 v{dx / sim.dt(), dy / sim.dt(), 0};
    sim.set_group_velocity(kMoving, v);
    sim.step();
    sim.set_group_velocity(kMoving, Vec3{});
    protocol::FireOptions o;
    o.force_tolerance = tolerance;
    o.max_iterations = 200'000;
    return protocol::fire_relax(
        sim, o, [&] { return std::abs(sim.group_force(kMoving).x) + std::abs(sim.group_force(kMoving).y); });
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
