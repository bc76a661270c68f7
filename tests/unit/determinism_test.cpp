// Every bond's force is computed the same way whichever thread computes it and each particle sums its own in
// a fixed order, so a run must be bit-identical on 1 and 2 threads. The strip is large enough (spheres +
// bonds well above kParallelFromWork) for a step to run in parallel; kernel_equivalence_test.cpp repeats this
// for every kernel.
#include <gtest/gtest.h>

#include <omp.h>

#include "engine/specimen/build.hpp"
#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

namespace {
std::vector<double> run(int threads) {
    omp_set_num_threads(threads);
    nlohmann::json sj = {{"shape", "rectangle"}, {"width_mm", 14}, {"length_mm", 32}, {"grip_length_mm", 2}};
    specimen::Specimen s = specimen::build_specimen("tensile", sj);
    EXPECT_GT(s.size() + s.bonds(), 4 * kParallelFromWork) << "too small to run in parallel";
    Material m = paper_material();
    m.normal_cohesion_Pa = m.shear_cohesion_Pa = 2e8;  // some bonds break within the run
    PaperModel sim(m, s, SimulationOptions{});
    sim.set_group_velocity(kMoving, {20.0, 0, 0});
    for (int i = 0; i < 3000; ++i) sim.step();
    std::vector<double> out(sim.particles().x);
    out.insert(out.end(), sim.particles().vy.begin(), sim.particles().vy.end());
    out.push_back(static_cast<double>(sim.broken_bonds()));
    return out;
}
}  // namespace

TEST(Determinism, BitIdenticalOnOneAndTwoThreads) {
    const auto a = run(1), b = run(2);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_GT(a.back(), 0) << "the run should break bonds so the test covers breakage";
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < a.size(); ++i) mismatches += a[i] != b[i];
    EXPECT_EQ(mismatches, 0u);
}
