// GroupReactionSums (engine/core/group_reaction_sums.hpp): a kinematic group's reaction is the sum of its
// members' forces, every member once, in an order that depends on the sphere numbering only, so any thread
// may sum any window in any order and the total is the same number.
#include "engine/core/group_reaction_sums.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace gmdem {
namespace {

constexpr std::size_t W = GroupReactionSums::kWindowSpheres;

// 5.3 windows of spheres: group 1 every third sphere, group 2 the spheres 700..1999, the rest free.
std::vector<std::uint8_t> groups_of(std::size_t n) {
    std::vector<std::uint8_t> g(n, 0);
    for (std::size_t i = 0; i < n; i += 3) g[i] = 1;
    for (std::size_t i = 700; i < std::min<std::size_t>(2000, n); ++i) g[i] = 2;
    return g;
}

TEST(GroupReactionSums, EachGroupsTotalIsTheSumOfItsMembersForcesExactly) {
    const std::size_t n = 5 * W + 150;
    const std::vector<std::uint8_t> g = groups_of(n);
    // Small integers: every partial sum is exact, so any order gives the true sum.
    std::vector<double> fx(n), fy(n), fz(n);
    for (std::size_t i = 0; i < n; ++i) {
        fx[i] = static_cast<double>(i % 97) - 40;
        fy[i] = static_cast<double>(i % 13);
        fz[i] = -static_cast<double>(i % 7);
    }
    double ex[3] = {}, ey[3] = {}, ez[3] = {};
    for (std::size_t i = 0; i < n; ++i) {
        ex[g[i]] += fx[i];
        ey[g[i]] += fy[i];
        ez[g[i]] += fz[i];
    }
    GroupReactionSums r;
    r.init(g, 2);
    ASSERT_EQ(r.windows(), 6u);
    for (std::uint32_t w : r.windows_with_members()) r.sum_window(w, fx.data(), fy.data(), fz.data());
    for (std::size_t k = 1; k <= 2; ++k) {
        EXPECT_EQ(r.total(k).x, ex[k]) << "group " << k;
        EXPECT_EQ(r.total(k).y, ey[k]) << "group " << k;
        EXPECT_EQ(r.total(k).z, ez[k]) << "group " << k;
    }
}

TEST(GroupReactionSums, WindowsSummedInAnyOrderGiveTheSameNumber) {
    const std::size_t n = 5 * W + 150;
    const std::vector<std::uint8_t> g = groups_of(n);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1e3, 1e3);
    std::vector<double> fx(n), fy(n), fz(n);
    for (std::size_t i = 0; i < n; ++i) fx[i] = u(rng), fy[i] = u(rng), fz[i] = u(rng);
    GroupReactionSums in_order, reversed;
    in_order.init(g, 2);
    reversed.init(g, 2);
    std::vector<std::uint32_t> ws = in_order.windows_with_members();
    for (std::uint32_t w : ws) in_order.sum_window(w, fx.data(), fy.data(), fz.data());
    std::reverse(ws.begin(), ws.end());
    for (std::uint32_t w : ws) reversed.sum_window(w, fx.data(), fy.data(), fz.data());
    // The documented order: each window's members left to right, then the windows left to right.
    for (std::size_t k = 1; k <= 2; ++k) {
        double sx = 0, sy = 0, sz = 0;
        for (std::size_t w = 0; w * W < n; ++w) {
            double px = 0, py = 0, pz = 0;
            for (std::size_t i = w * W; i < std::min(n, (w + 1) * W); ++i)
                if (g[i] == k) px += fx[i], py += fy[i], pz += fz[i];
            sx += px, sy += py, sz += pz;
        }
        EXPECT_EQ(in_order.total(k).x, sx);
        EXPECT_EQ(in_order.total(k).y, sy);
        EXPECT_EQ(in_order.total(k).z, sz);
        EXPECT_EQ(reversed.total(k).x, in_order.total(k).x);
        EXPECT_EQ(reversed.total(k).y, in_order.total(k).y);
        EXPECT_EQ(reversed.total(k).z, in_order.total(k).z);
    }
}

TEST(GroupReactionSums, AWindowIsInsideARangeOnlyWhenAllItsSpheresAre) {
    const std::size_t n = 5 * W + 150;  // the last window holds 150 spheres
    GroupReactionSums r;
    r.init(groups_of(n), 2);
    EXPECT_EQ(r.windows_inside(0, n), (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(r.windows_inside(W, 3 * W), (std::vector<std::uint32_t>{1, 2}));
    EXPECT_EQ(r.windows_inside(W + 1, 3 * W), (std::vector<std::uint32_t>{2}));
    EXPECT_EQ(r.windows_inside(W, 3 * W - 1), (std::vector<std::uint32_t>{1}));
    EXPECT_EQ(r.windows_inside(5 * W, n), (std::vector<std::uint32_t>{5}));
    EXPECT_TRUE(r.windows_inside(5 * W, n - 1).empty());
}

TEST(GroupReactionSums, WindowsWithoutMembersAreSkipped) {
    std::vector<std::uint8_t> g(4 * W, 0);
    g[10] = 1;
    g[3 * W + 5] = 1;
    GroupReactionSums r;
    r.init(g, 1);
    EXPECT_EQ(r.windows_with_members(), (std::vector<std::uint32_t>{0, 3}));
    std::vector<double> f(g.size(), 0);
    f[10] = 2.5;
    f[3 * W + 5] = -1;
    f[W + 1] = 100;  // a free sphere
    r.sum_window(0, f.data(), f.data(), f.data());
    r.sum_window(3, f.data(), f.data(), f.data());
    EXPECT_EQ(r.total(1).x, 1.5);
}

}  // namespace
}  // namespace gmdem
