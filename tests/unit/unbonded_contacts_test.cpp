// The candidate list of unbonded contacts (engine/core/unbonded_contacts.hpp) against the definition it
// implements, checked pair by pair over all n (n - 1) / 2 pairs: (i, j) is a candidate exactly when
// |x_i - x_j| <= r_i + r_j + skin, the two are not bonded and not of one rigid group.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "engine/core/unbonded_contacts.hpp"

namespace {

using gmdem::Material;
using gmdem::Particles;
using gmdem::UnbondedContacts;
using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

struct Scene {
    Particles p;
    std::vector<std::uint32_t> bond_a, bond_b, adj_offset, adj;

    // Adjacency in the engine's form: entry (bond << 1) | side, side 1 when the sphere is the bond's b.
    void index_bonds() {
        const std::size_t n = p.size();
        std::vector<std::vector<std::uint32_t>> per(n);
        for (std::uint32_t k = 0; k < bond_a.size(); ++k) {
            per[bond_a[k]].push_back(k << 1);
            per[bond_b[k]].push_back(k << 1 | 1u);
        }
        adj_offset.assign(1, 0);
        adj.clear();
        for (const auto& v : per) {
            adj.insert(adj.end(), v.begin(), v.end());
            adj_offset.push_back(static_cast<std::uint32_t>(adj.size()));
        }
    }
};

PairSet brute_force(const Scene& s, double skin) {
    PairSet bonded;
    for (std::size_t k = 0; k < s.bond_a.size(); ++k)
        bonded.insert({std::min(s.bond_a[k], s.bond_b[k]), std::max(s.bond_a[k], s.bond_b[k])});
    PairSet out;
    const Particles& p = s.p;
    for (std::uint32_t i = 0; i < p.size(); ++i)
        for (std::uint32_t j = i + 1; j < p.size(); ++j) {
            const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
            const double reach = p.radius[i] + p.radius[j] + skin;
            if (dx * dx + dy * dy + dz * dz > reach * reach) continue;
            if (p.group[i] > 0 && p.group[i] == p.group[j]) continue;
            if (bonded.count({i, j})) continue;
            out.insert({i, j});
        }
    return out;
}

PairSet candidates_of(Scene& s, UnbondedContacts& c) {
    s.index_bonds();
    Material m;
    m.friction_angle_rad = 0.5;
    c.init(s.p, s.adj_offset, s.adj, s.bond_a, s.bond_b, 1e6, m);
    c.rebuild_now(s.p);
    const auto list = c.candidates();
    PairSet out(list.begin(), list.end());
    EXPECT_EQ(out.size(), list.size()) << "a pair listed twice";
    return out;
}

// n spheres of radius 0.5-1 mm in a box of the given size [m]; a few rigid groups; bonds between some
// near neighbours.
Scene random_cloud(std::size_t n, double lx, double ly, double lz, unsigned seed) {
    Scene s;
    s.p.resize(n, false);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(0, lx), uy(0, ly), uz(0, lz), ur(0.5e-3, 1e-3), u01(0, 1);
    for (std::size_t i = 0; i < n; ++i) {
        s.p.x[i] = ux(rng);
        s.p.y[i] = uy(rng);
        s.p.z[i] = uz(rng);
        s.p.radius[i] = ur(rng);
        const double g = u01(rng);
        s.p.group[i] = g < 0.1 ? 1 : g < 0.2 ? 2 : 0;
    }
    for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = i + 1; j < n; ++j) {
            const double dx = s.p.x[j] - s.p.x[i], dy = s.p.y[j] - s.p.y[i], dz = s.p.z[j] - s.p.z[i];
            if (dx * dx + dy * dy + dz * dz < 4e-6 && u01(rng) < 0.5) {
                s.bond_a.push_back(i);
                s.bond_b.push_back(j);
            }
        }
    return s;
}

TEST(UnbondedContactCandidates, ADenseCloudListsExactlyThePairsWithinReach) {
    Scene s = random_cloud(1500, 0.03, 0.03, 0.03, 7);
    UnbondedContacts c;
    const PairSet got = candidates_of(s, c);
    const PairSet want = brute_force(s, c.skin());
    EXPECT_GT(want.size(), 400u);  // the scene does have candidates of every kind to miss
    EXPECT_EQ(got, want);
}

TEST(UnbondedContactCandidates, AFlatSheetAndAFarFragmentAreBothSearched) {
    // All centres in one plane (a zero-height bounding box) plus a cluster 0.5 m away: cells on both sides
    // of the empty space between them, and cells at the box's faces, whose neighbour keys cross the margin.
    Scene s = random_cloud(1200, 0.04, 0.04, 0.0, 11);
    Scene far = random_cloud(300, 0.01, 0.01, 0.01, 12);
    const std::size_t n0 = s.p.size(), n = n0 + far.p.size();
    Particles q;
    q.resize(n, false);
    for (std::size_t i = 0; i < n; ++i) {
        const Particles& from = i < n0 ? s.p : far.p;
        const std::size_t k = i < n0 ? i : i - n0;
        q.x[i] = from.x[k] + (i < n0 ? 0.0 : 0.5);
        q.y[i] = from.y[k];
        q.z[i] = from.z[k] + (i < n0 ? 0.0 : 0.3);
        q.radius[i] = from.radius[k];
        q.group[i] = from.group[k];
    }
    for (std::size_t k = 0; k < far.bond_a.size(); ++k) {
        s.bond_a.push_back(far.bond_a[k] + static_cast<std::uint32_t>(n0));
        s.bond_b.push_back(far.bond_b[k] + static_cast<std::uint32_t>(n0));
    }
    s.p = q;
    UnbondedContacts c;
    const PairSet got = candidates_of(s, c);
    const PairSet want = brute_force(s, c.skin());
    EXPECT_GT(want.size(), 500u);
    EXPECT_EQ(got, want);
}

TEST(UnbondedContactCandidates, PairsJustInsideAndJustOutsideTheReach) {
    // Pairs along every axis and diagonal at the reach (r_i + r_j + skin) times 1 -/+ 1e-9: the first are
    // candidates, the second not, wherever the cell boundaries fall.
    Scene s;
    const double r = 1e-3, skin = 0.3 * r, reach = 2 * r + skin;
    const double dirs[][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, -1, 1}, {-1, 1, 1}};
    std::vector<std::array<double, 3>> pts;
    for (int k = 0; k < 6; ++k) {
        const double* d = dirs[k];
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int f = 0; f < 2; ++f) {
            const double dist = reach * (f == 0 ? 1 - 1e-9 : 1 + 1e-9);
            const double base[3] = {0.01 * k, 0.013 * f, 0.007 * k};
            pts.push_back({base[0], base[1], base[2]});
            pts.push_back(
                {base[0] + dist * d[0] / len, base[1] + dist * d[1] / len, base[2] + dist * d[2] / len});
        }
    }
    s.p.resize(pts.size(), false);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        s.p.x[i] = pts[i][0];
        s.p.y[i] = pts[i][1];
        s.p.z[i] = pts[i][2];
        s.p.radius[i] = r;
    }
    UnbondedContacts c;
    const PairSet got = candidates_of(s, c);
    ASSERT_DOUBLE_EQ(c.skin(), skin);
    PairSet want;
    for (std::uint32_t k = 0; k < 6; ++k) want.insert({4 * k, 4 * k + 1});
    EXPECT_EQ(got, want);
    EXPECT_EQ(got, brute_force(s, skin));
}

// n x n spheres of radius r on a hexagonal lattice in the plane z = 0, every nearest pair bonded when
// bond_nearest (its nearest unbonded neighbours are then 2 sqrt(3) r apart: a gap of 1.46 r).
Scene hex_sheet(int n, double r, bool bond_nearest) {
    Scene s;
    s.p.resize(static_cast<std::size_t>(n * n), false);
    for (int row = 0; row < n; ++row)
        for (int col = 0; col < n; ++col) {
            const auto i = static_cast<std::size_t>(row * n + col);
            s.p.x[i] = 2 * r * (col + 0.5 * (row % 2));
            s.p.y[i] = std::sqrt(3.0) * r * row;
            s.p.radius[i] = r;
        }
    if (bond_nearest)
        for (std::uint32_t i = 0; i < s.p.size(); ++i)
            for (std::uint32_t j = i + 1; j < s.p.size(); ++j) {
                const double dx = s.p.x[j] - s.p.x[i], dy = s.p.y[j] - s.p.y[i];
                if (dx * dx + dy * dy < 4 * r * r * (1 + 1e-9)) {
                    s.bond_a.push_back(i);
                    s.bond_b.push_back(j);
                }
            }
    return s;
}

TEST(UnbondedContactCandidates, TheSkinIsEightTenthsOfTheSmallestUnbondedGapWithinLimits) {
    const double r = 1e-3;
    {  // a bonded hexagonal sheet: 0.8 x 1.46 r is above the widest skin, r
        Scene s = hex_sheet(12, r, true);
        UnbondedContacts c;
        EXPECT_TRUE(candidates_of(s, c).empty());
        EXPECT_DOUBLE_EQ(c.skin(), 1.0 * r);
    }
    {  // two unbonded spheres 0.5 r apart: 0.4 r
        Scene s;
        s.p.resize(2, false);
        s.p.x[1] = 2.5 * r;
        s.p.radius[0] = s.p.radius[1] = r;
        UnbondedContacts c;
        const PairSet got = candidates_of(s, c);
        EXPECT_NEAR(c.skin(), 0.4 * r, 1e-12 * r);
        EXPECT_TRUE(got.empty());  // 2.5 r apart, beyond the reach 2 r + 0.4 r
    }
    {  // the same sheet unbonded: its neighbours touch, so the narrowest skin, 0.3 r
        Scene s = hex_sheet(12, r, false);
        UnbondedContacts c;
        const PairSet got = candidates_of(s, c);
        EXPECT_DOUBLE_EQ(c.skin(), 0.3 * r);
        EXPECT_EQ(got, brute_force(s, c.skin()));
    }
}

}  // namespace
