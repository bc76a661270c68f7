// Hexagonal close-packed lattice and its bonds (engine/specimen/hex_lattice.*), checked against
// independent expectations: distances computed from the coordinates, a brute-force cell-grid neighbour
// search, closed-form bond counts, coordination numbers of a perfect HCP crystal.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <map>
#include <numbers>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "engine/specimen/hex_lattice.hpp"
#include "engine/specimen/outline_disc.hpp"
#include "engine/specimen/outline_rectangle.hpp"
#include "engine/specimen/paper_block.hpp"

namespace gs = gmdem::specimen;

namespace {

constexpr double kD = 0.3e-3;

using Pair = std::pair<std::uint32_t, std::uint32_t>;

// All pairs with centre distance <= d (1 + 1e-6), by a cell grid (independent of the lattice). The cell side
// is a little over the search radius so that touching pairs are at most one cell apart whatever round-off.
std::set<Pair> touching_pairs(const gs::Specimen& s, double d) {
    const double side = 1.01 * d;
    std::map<std::tuple<long, long, long>, std::vector<std::uint32_t>> cells;
    auto cell = [&](std::size_t k) {
        return std::tuple<long, long, long>{static_cast<long>(std::floor(s.x[k] / side)),
                                            static_cast<long>(std::floor(s.y[k] / side)),
                                            static_cast<long>(std::floor(s.z[k] / side))};
    };
    for (std::size_t k = 0; k < s.size(); ++k) cells[cell(k)].push_back(static_cast<std::uint32_t>(k));
    const double lim2 = d * d * (1 + 1e-6) * (1 + 1e-6);
    std::set<Pair> out;
    for (std::size_t k = 0; k < s.size(); ++k) {
        const auto [cx, cy, cz] = cell(k);
        for (long dx = -1; dx <= 1; ++dx)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dz = -1; dz <= 1; ++dz) {
                    const auto it = cells.find({cx + dx, cy + dy, cz + dz});
                    if (it == cells.end()) continue;
                    for (std::uint32_t o : it->second) {
                        if (o <= k) continue;
                        const double ex = s.x[o] - s.x[k], ey = s.y[o] - s.y[k], ez = s.z[o] - s.z[k];
                        if (ex * ex + ey * ey + ez * ez <= lim2)
                            out.insert({static_cast<std::uint32_t>(k), o});
                    }
                }
    }
    return out;
}

std::vector<int> coordination(const gs::Specimen& s) {
    std::vector<int> c(s.size(), 0);
    for (std::size_t b = 0; b < s.bonds(); ++b) ++c[s.bond_i[b]], ++c[s.bond_j[b]];
    return c;
}

double bond_length(const gs::Specimen& s, std::size_t b) {
    const auto i = s.bond_i[b], j = s.bond_j[b];
    return std::hypot(s.x[j] - s.x[i], s.y[j] - s.y[i], s.z[j] - s.z[i]);
}

gs::Specimen disc(double radius_m, int layers, double angle_deg = 0) {
    gs::LatticeSpec spec;
    spec.sphere_diameter_m = kD;
    spec.layers = layers;
    spec.lattice_angle_rad = angle_deg * std::numbers::pi / 180;
    return gs::fill_hex_lattice(gs::DiscOutline(radius_m), spec);
}

}  // namespace

TEST(SpecimenLattice, EveryBondHasLengthDAndIsListedOnceSorted) {
    const auto s = disc(4e-3, 4, 17);
    ASSERT_GT(s.bonds(), 0u);
    for (std::size_t b = 0; b < s.bonds(); ++b) {
        ASSERT_LT(s.bond_i[b], s.bond_j[b]);
        ASSERT_NEAR(bond_length(s, b) / kD, 1.0, 1e-9) << "bond " << b;
        if (b > 0) {
            ASSERT_TRUE(std::pair(s.bond_i[b - 1], s.bond_j[b - 1]) < std::pair(s.bond_i[b], s.bond_j[b]))
                << "bonds not strictly sorted at " << b;
        }
    }
}

TEST(SpecimenLattice, BondsAreExactlyTheTouchingPairsOfABruteForceSearch) {
    for (double angle : {0.0, 30.0, 90.0, -41.0}) {
        const auto s = disc(3e-3, 5, angle);
        std::set<Pair> bonds;
        for (std::size_t b = 0; b < s.bonds(); ++b) bonds.insert({s.bond_i[b], s.bond_j[b]});
        EXPECT_EQ(bonds.size(), s.bonds()) << "duplicate bonds at angle " << angle;
        const auto touching = touching_pairs(s, kD);
        std::vector<Pair> missing, extra;
        std::set_difference(touching.begin(), touching.end(), bonds.begin(), bonds.end(),
                            std::back_inserter(missing));
        std::set_difference(bonds.begin(), bonds.end(), touching.begin(), touching.end(),
                            std::back_inserter(extra));
        EXPECT_TRUE(missing.empty()) << missing.size() << " touching pairs without a bond at angle " << angle
                                     << ", first (" << missing.front().first << ", " << missing.front().second
                                     << ")";
        EXPECT_TRUE(extra.empty()) << extra.size() << " bonds between non-touching spheres at angle "
                                   << angle;
    }
}

TEST(SpecimenLattice, SpheresTouchButNeverOverlap) {
    // Nearest non-bonded distance in HCP is d sqrt(2); no pair may be closer than d (1 - 1e-9).
    const auto s = disc(2e-3, 3, 12);
    const auto pairs = touching_pairs(s, kD * 0.999);  // would catch any overlap
    EXPECT_TRUE(pairs.empty());
}

TEST(SpecimenLattice, InteriorCoordinationIs6InPlaneAnd12InHcp) {
    const double radius = 5e-3;
    const auto one = disc(radius, 1);
    const auto c1 = coordination(one);
    std::size_t interior1 = 0;
    for (std::size_t k = 0; k < one.size(); ++k) {
        if (std::hypot(one.x[k], one.y[k]) < radius - 2 * kD) {
            ++interior1;
            EXPECT_EQ(c1[k], 6) << "sphere " << k;
        }
        EXPECT_LE(c1[k], 6);
    }
    EXPECT_GT(interior1, 700u);  // ~ pi (5 - 0.6)^2 mm^2 / 0.0779 mm^2 = 780

    const auto many = disc(radius, 5);
    const auto c = coordination(many);
    std::size_t interior = 0;
    for (std::size_t k = 0; k < many.size(); ++k) {
        EXPECT_LE(c[k], 12);
        const bool inner_layer = many.layer[k] > 0 && many.layer[k] < 4;
        if (inner_layer && std::hypot(many.x[k], many.y[k]) < radius - 2 * kD) {
            ++interior;
            EXPECT_EQ(c[k], 12) << "sphere " << k << " layer " << int(many.layer[k]);
        }
    }
    EXPECT_GT(interior, 2000u);
}

TEST(SpecimenLattice, EachSphereTouchesThreeInEachAdjacentLayer) {
    const double radius = 4e-3;
    const auto s = disc(radius, 3);
    std::vector<int> up(s.size(), 0), down(s.size(), 0);
    for (std::size_t b = 0; b < s.bonds(); ++b) {
        auto lo = s.bond_i[b], hi = s.bond_j[b];
        if (s.layer[lo] > s.layer[hi]) std::swap(lo, hi);  // index order is not layer order (rows interleave)
        if (s.layer[hi] == s.layer[lo] + 1) {
            ++up[lo], ++down[hi];
        } else {
            EXPECT_EQ(s.layer[lo], s.layer[hi]);  // bonds join the same or adjacent layers only
        }
    }
    for (std::size_t k = 0; k < s.size(); ++k) {
        if (std::hypot(s.x[k], s.y[k]) > radius - 2 * kD) continue;
        if (s.layer[k] < 2) {
            EXPECT_EQ(up[k], 3) << k;
        }
        if (s.layer[k] > 0) {
            EXPECT_EQ(down[k], 3) << k;
        }
    }
}

TEST(SpecimenLattice, LayersAreStackedAtHcpSpacingFromZZero) {
    const auto s = disc(2e-3, 6);
    const double hz = kD * std::sqrt(2.0 / 3.0);
    for (std::size_t k = 0; k < s.size(); ++k) ASSERT_NEAR(s.z[k], s.layer[k] * hz, 1e-15);
    EXPECT_EQ(*std::min_element(s.layer.begin(), s.layer.end()), 0);
    EXPECT_EQ(*std::max_element(s.layer.begin(), s.layer.end()), 5);
    // Order: row by row (lattice index j, increasing y at angle 0), within a row the layers in turn, along a
    // row increasing x. So the spheres come in (row, layer) blocks of equal y and layer; the next block is a
    // higher layer of the same row (the B layers sit d / (2 sqrt 3) off the A layers in y) or a new row
    // (y up by at least d (sqrt 3 / 2 - 1 / (2 sqrt 3)) = 0.58 d).
    const double b_offset = kD / (2 * std::sqrt(3.0));
    std::size_t blocks = 1, rows = 1;
    for (std::size_t k = 1; k < s.size(); ++k) {
        const double dy = s.y[k] - s.y[k - 1];
        if (s.layer[k] == s.layer[k - 1] && std::abs(dy) < 1e-12) {
            ASSERT_GT(s.x[k], s.x[k - 1]) << k;
            continue;
        }
        ++blocks;
        if (s.layer[k] > s.layer[k - 1] && std::abs(dy) < b_offset + 1e-12) continue;  // same row, next layer
        ASSERT_GT(dy, 0.5 * kD) << "sphere " << k
                                << " starts neither the next layer of its row nor a new row";
        ++rows;
    }
    EXPECT_GT(blocks, 3 * rows);                // most rows have several layers in turn
    EXPECT_NEAR(5 * hz + kD, 1.5e-3, 0.05e-3);  // 6 layers of 0.3 mm ~ 1.5 mm
}

TEST(SpecimenLattice, OneLayerBrickBlockHasClosedFormBondCount) {
    // m rows of n sites, rows offset by d/2 (the paper block): in-row m (n - 1) bonds, 2n - 1 between two
    // adjacent rows: 3mn - 2m - 2n + 1 = 3N minus the boundary's missing half-bonds.
    const double d = kD;
    const double length = 386 * d, width = 74 * d * std::sqrt(3.0) / 2;
    const auto s = gs::fill_hex_lattice(gs::RectangleOutline(length, width),
                                        gs::paper_block::lattice_for(length, width, d, 0, 1));
    const std::size_t m = 74, n = 386;
    ASSERT_EQ(s.size(), m * n);
    EXPECT_EQ(s.bonds(), 3 * m * n - 2 * m - 2 * n + 1);
}

TEST(SpecimenLattice, OneLayerDiscBondCountIs3NMinusAPerimeterTerm) {
    const double radius = 8e-3;
    const auto s = disc(radius, 1, 7);
    const double missing = 3.0 * static_cast<double>(s.size()) - static_cast<double>(s.bonds());
    const double perimeter_sites = 2 * std::numbers::pi * radius / kD;
    // Each boundary site misses 1 to 3 of its 6 half-bonds on a smooth outline.
    EXPECT_GT(missing, 0.5 * perimeter_sites);
    EXPECT_LT(missing, 2.0 * perimeter_sites);
}

TEST(SpecimenLattice, RowsFollowTheLatticeAngle) {
    auto count_dir = [](const gs::Specimen& s, double ux, double uy) {
        std::size_t n = 0;
        for (std::size_t b = 0; b < s.bonds(); ++b) {
            const auto i = s.bond_i[b], j = s.bond_j[b];
            const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
            if (std::abs(dx * ux + dy * uy) > kD * (1 - 1e-9)) ++n;  // bond parallel to (ux, uy)
        }
        return n;
    };
    gs::LatticeSpec spec;
    spec.sphere_diameter_m = kD;
    const gs::RectangleOutline rect(6e-3, 6e-3);
    const auto a0 = gs::fill_hex_lattice(rect, spec);
    spec.lattice_angle_rad = std::numbers::pi / 2;
    const auto a90 = gs::fill_hex_lattice(rect, spec);
    EXPECT_GT(count_dir(a0, 1, 0), 300u);
    EXPECT_EQ(count_dir(a0, 0, 1), 0u);
    EXPECT_GT(count_dir(a90, 0, 1), 300u);
    EXPECT_EQ(count_dir(a90, 1, 0), 0u);
    EXPECT_NEAR(a90.lattice_angle_rad, std::numbers::pi / 2, 1e-15);
}

TEST(SpecimenLattice, SixLayerPaperBlockIsFastAndExact) {
    // 171,384 spheres: the paper's 6-layer tensile count; must build in well under a second (Release).
    const double d = kD;
    const double length = 386 * d, width = 74 * d * std::sqrt(3.0) / 2;
    const auto t0 = std::chrono::steady_clock::now();
    const auto s = gs::fill_hex_lattice(gs::RectangleOutline(length, width),
                                        gs::paper_block::lattice_for(length, width, d, 0, 6));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(s.size(), 171384u);
    // Interlayer: every B site sits on 3 A sites and vice versa except at the block's edges.
    EXPECT_GT(s.bonds(), 5 * 84773u);
#ifdef NDEBUG
    EXPECT_LT(seconds, 0.5) << "took " << seconds << " s";
#else
    EXPECT_LT(seconds, 20.0) << "took " << seconds << " s";
#endif
    std::printf("paper block 6 layers: %zu spheres, %zu bonds, built in %.3f s\n", s.size(), s.bonds(),
                seconds);
}
