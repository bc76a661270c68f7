// Longitudinal wave along an undamped chain of bonded spheres: the long-wave speed of a mass-spring chain is
// c = d sqrt(Kn / m). A step in velocity at one end travels at c; we time its half-amplitude front.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

TEST(Chain, StepWaveTravelsAtSqrtKnOverMTimesSpacing) {
    const double r = 0.15e-3, d = 2 * r;
    const int n = 400;
    specimen::Specimen s;
    add_sphere(s, 0, 0, 0, r, specimen::Tag::GripMoving);
    for (int i = 1; i < n; ++i) {
        add_sphere(s, i * d, 0, 0, r, specimen::Tag::Free);
        add_bond(s, static_cast<std::uint32_t>(i - 1), static_cast<std::uint32_t>(i));
    }
    const Material m = paper_material();
    SimulationOptions o;
    o.local_damping = 0;
    o.timestep_safety = 0.2;
    PaperModel sim(m, s, o);
    const double v0 = 1e-3;
    sim.set_group_velocity(kMoving, {v0, 0, 0});
    const double mass = m.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double c = d * std::sqrt(m.particle_modulus_Pa * r / mass);
    std::vector<double> arrival(n, -1);
    const double t_end = 400 * d / c;
    while (sim.time() < t_end) {
        sim.step();
        for (int k = 100; k <= 300; k += 50)
            if (arrival[k] < 0 && sim.particles().vx[k] > 0.5 * v0) arrival[k] = sim.time();
    }
    ASSERT_GT(arrival[100], 0);
    ASSERT_GT(arrival[300], 0);
    const double c_measured = 200 * d / (arrival[300] - arrival[100]);
    EXPECT_NEAR(c_measured / c, 1.0, 0.01) << "c = " << c << " m/s";
}
