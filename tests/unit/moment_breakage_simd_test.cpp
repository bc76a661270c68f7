// The AVX-512 moment sweep decides a bond's breakage by its bending and twisting moments (eqs. 7-8 against
// YADE's strengths, engine/core/bond_law_cohesive_brittle.hpp) as the scalar law does, on both sides of the
// shortcut that skips the parts where |M|^2 is at most a quarter of the smaller strength's square
// (engine/core/bond_kernel_avx512.cpp). Eight bonds of one slot, at rest and at their rest length, each with
// a moment set by hand: the expectation is the analytic one, |M_bend| > M_r or |M_twist| > M_t.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/bond_kernel.hpp"
#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_status.hpp"

namespace gmdem {
namespace {

using Law = CohesiveBrittleLaw<true>;

struct alignas(64) Lanes24 {
    std::array<double, 24> v{};  // x, y, z of 8 lanes (the slot layout's 3-vector)
};

struct Case {
    double twist_of_mt, bend_of_mr;  // the moment's parts, as fractions of the strengths
};

// uniform: one record of constants and radius[0] for every sphere (the lattices' case), or one record per
// slot and each sphere's radius read (the sweep's other paths), with lane l's strengths scaled by 1 + l / 8.
class MomentBreakageSimd : public ::testing::TestWithParam<bool> {};

TEST_P(MomentBreakageSimd, BreaksExactlyTheBondsWhoseBendingOrTwistingPartExceedsItsStrength) {
    if (!simd_kernels_supported()) GTEST_SKIP() << "no AVX-512 on this CPU";
    const bool uniform = GetParam();
    Law::Constants c;
    c.kn = 1e6;
    c.ks = 1e6;
    c.kr = 1e-2;
    c.ktw = 2e-2;
    c.fn_max = 10;
    c.fs_max = 10;
    c.mr_max = 2e-3;  // the smaller strength sets the shortcut's bound: |M| <= 0.5 M_r
    c.mt_max = 3e-3;
    const double r = 1e-3;
    // Lanes 0-2 below the bound (0.5 M_r), lanes 3-7 above it: 3 and 4 hold, 5-7 break.
    const std::array<Case, 8> cases = {{{0.0, 0.3},
                                        {0.2, 0.3},
                                        {0.33, 0.0},
                                        {0.0, 0.9},
                                        {0.6, 0.7},
                                        {0.0, 1.001},
                                        {1.001, 0.0},
                                        {0.9, 1.01}}};

    // Owners 0-7 (chunk 0), partners 8-15 (chunk 1) along +x at the rest length 2r: the frame is n = x, no
    // tilt, no twist, no spin, so the moment enters the breakage check as set.
    std::vector<double> x(16), y(16, 0.0), z(16, 0.0), zero(16, 0.0), radius(16, r);
    for (int l = 0; l < 8; ++l) {
        x[l] = 0.01 * l;
        y[l] = 0.01 * l;
        x[8 + l] = x[l] + 2 * r;
        y[8 + l] = y[l];
    }
    alignas(64) std::array<std::uint32_t, 8> partner{}, back{};
    for (int l = 0; l < 8; ++l) {
        partner[l] = static_cast<std::uint32_t>(8 + l);
        back[l] = static_cast<std::uint32_t>(24 + l);  // chunk 1's only back entry
    }
    Lanes24 shear, moment, own, own_t;
    alignas(64) std::array<double, 48> f_back{}, t_back{};
    alignas(64) std::array<std::uint8_t, 8> status{};  // Bonded
    std::array<Law::Constants, 8> per_slot;
    for (int l = 0; l < 8; ++l) {
        per_slot[l] = c;
        if (!uniform) {
            per_slot[l].mr_max *= 1 + l / 8.0;
            per_slot[l].mt_max *= 1 + l / 8.0;
        }
        moment.v[l] = cases[l].twist_of_mt * per_slot[l].mt_max;     // along n
        moment.v[8 + l] = cases[l].bend_of_mr * per_slot[l].mr_max;  // across n
        moment.v[16 + l] = 0.0;
    }

    simd::SlotBondArgs a{};
    a.x = x.data();
    a.y = y.data();
    a.z = z.data();
    a.vx = a.vy = a.vz = zero.data();
    a.wx = a.wy = a.wz = zero.data();
    a.radius = radius.data();
    a.n = 16;
    a.owned_slots = 1;
    a.uniform_radius = uniform;
    a.partner = partner.data();
    a.back_entry = back.data();
    a.constants = uniform ? static_cast<const void*>(&c) : static_cast<const void*>(per_slot.data());
    a.uniform_constants = uniform;
    a.shear = shear.v.data();
    a.moment = moment.v.data();
    a.status = status.data();
    a.f_back = f_back.data();
    a.t_back = t_back.data();
    a.dt = 1e-8;
    const std::array<std::uint32_t, 1> chunks = {0};
    simd::BondSweepStats stats;
    simd::brittle_moments_bond_sweep(a, chunks.data(), 1, nullptr, true, own.v.data(), own_t.v.data(),
                                     nullptr, stats);

    std::uint64_t expected_breaks = 0;
    for (int l = 0; l < 8; ++l) {
        const bool breaks = cases[l].twist_of_mt > 1 || cases[l].bend_of_mr > 1;
        expected_breaks += breaks ? 1 : 0;
        EXPECT_EQ(status[l] != static_cast<std::uint8_t>(BondStatus::Bonded), breaks)
            << "lane " << l << ": twist " << cases[l].twist_of_mt << " M_t, bending " << cases[l].bend_of_mr
            << " M_r";
        if (!breaks) {  // an intact bond keeps its moment and passes it on as torques (-M on A, +M on B)
            EXPECT_EQ(moment.v[8 + l], cases[l].bend_of_mr * per_slot[l].mr_max) << "lane " << l;
            EXPECT_EQ(own_t.v[8 + l], -moment.v[8 + l]) << "lane " << l;
        }
    }
    EXPECT_EQ(stats.broke, expected_breaks);
}

INSTANTIATE_TEST_SUITE_P(Constants, MomentBreakageSimd, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& i) {
                             return i.param ? "uniform" : "per_slot";
                         });

}  // namespace
}  // namespace gmdem
