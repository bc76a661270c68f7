// Without damping, a free vibrating sheet keeps kinetic + elastic energy constant: leapfrog is symplectic,
// so the total oscillates at O((omega dt)^2) without drift.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/specimen/build.hpp"
#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

TEST(Energy, ConservedWithoutDamping) {
    nlohmann::json sj = {
        {"shape", "rectangle"}, {"width_mm", 3}, {"length_mm", 6}, {"grip_length_mm", 0.0001}};
    specimen::Specimen s = specimen::build_specimen("tensile", sj);
    for (auto& t : s.tag) t = specimen::Tag::Free;  // no grips: a free sheet
    Material m = paper_material();
    m.normal_cohesion_Pa = m.shear_cohesion_Pa = 1e13;
    SimulationOptions o;
    o.local_damping = 0;
    o.timestep_safety = 0.3;
    PaperModel sim(m, s, o);
    auto& p = sim.model().particles();
    std::mt19937 rng(42);
    std::normal_distribution<double> g(0, 1e-2);
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.vx[i] = g(rng);
        p.vy[i] = g(rng);
        p.vz[i] = g(rng);
    }
    // Let the energy move into the springs, then watch for drift.
    for (int i = 0; i < 2000; ++i) sim.step();
    auto total = [&] { return sim.kinetic_energy() + sim.elastic_energy(); };
    double e0 = 0;
    for (int i = 0; i < 200; ++i) {
        sim.step();
        e0 += total() / 200;
    }
    double emin = 1e300, emax = 0;
    for (int i = 0; i < 20000; ++i) {
        sim.step();
        if (i % 50 == 0) {
            emin = std::min(emin, total());
            emax = std::max(emax, total());
        }
    }
    double e1 = 0;
    for (int i = 0; i < 200; ++i) {
        sim.step();
        e1 += total() / 200;
    }
    EXPECT_NEAR(e1 / e0, 1.0, 2e-3) << "drift";
    EXPECT_LT((emax - emin) / e0, 0.05) << "oscillation";
    EXPECT_EQ(sim.broken_bonds(), 0u);
}
