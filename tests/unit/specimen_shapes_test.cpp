// Specimen shapes through the entry point build_specimen (engine/specimen/build.hpp): outlines, counts
// against the paper (Meidani, Meguid & Chouinard, section 2.2) and against area / cell area, tags, marks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/specimen/build.hpp"
#include "engine/specimen/outline_d6693.hpp"

namespace gs = gmdem::specimen;
using nlohmann::json;

namespace {

constexpr double kD = 0.3e-3;
const double kCell = std::sqrt(3.0) / 2 * kD * kD;  // area per sphere of one hexagonal layer

std::size_t count_tag(const gs::Specimen& s, gs::Tag t) {
    return static_cast<std::size_t>(std::count(s.tag.begin(), s.tag.end(), t));
}

std::size_t count_layer(const gs::Specimen& s, int l) {
    return static_cast<std::size_t>(std::count(s.layer.begin(), s.layer.end(), static_cast<std::uint8_t>(l)));
}

gs::Specimen tensile(json j) {
    return gs::build_specimen("tensile", j);
}
gs::Specimen puncture(json j) {
    return gs::build_specimen("puncture", j);
}

}  // namespace

// ---- ASTM D638 Type IV outline (as D6693 uses it) ----

TEST(SpecimenTypeIV, OutlineMatchesTheD638Dimensions) {
    const gs::TypeIVOutline full(gs::TypeIVDimsMm{}, 1.0, 57.5e-3);  // the whole 115 mm dumbbell
    EXPECT_TRUE(full.contains(0, 2.9e-3));
    EXPECT_FALSE(full.contains(0, 3.2e-3));
    EXPECT_TRUE(full.contains(16.4e-3, -2.99e-3));  // narrow section, 33 mm long
    // Reverse curve: cos t = 1 - 6.5 / 39 = 5/6, the wide tab starts at 16.5 + 39 sin t = 38.058 mm.
    EXPECT_NEAR(full.wide_start_m(), 16.5e-3 + 39e-3 * std::sqrt(11.0) / 6, 1e-12);
    EXPECT_NEAR(full.arcs_meet_m(), 16.5e-3 + 14e-3 * std::sqrt(11.0) / 6, 1e-12);
    // Arc 1 leaves the narrow edge tangentially, arc 2 meets the wide edge tangentially; continuous width.
    EXPECT_NEAR(full.half_width_m(16.5e-3 + 1e-6), 3e-3, 1e-9);
    EXPECT_NEAR(full.half_width_m(full.wide_start_m() - 1e-6), 9.5e-3, 1e-9);
    EXPECT_NEAR(full.half_width_m(full.arcs_meet_m() - 1e-9), full.half_width_m(full.arcs_meet_m() + 1e-9),
                3e-9);
    // Where the two arcs meet the rise of arc 1 is R (1 - cos t) = 14/6 mm.
    EXPECT_NEAR(full.half_width_m(full.arcs_meet_m()), 3e-3 + 14e-3 / 6, 1e-12);
    for (double x : {-40e-3, 40e-3, -50e-3, 50e-3}) {
        EXPECT_TRUE(full.contains(x, 9.0e-3)) << x;  // wide tab, 19 mm
        EXPECT_TRUE(full.contains(x, -9.4e-3)) << x;
        EXPECT_FALSE(full.contains(x, 9.6e-3)) << x;
    }
    // x = +-30 mm is still on the RO = 25 mm arc: half width 9.5 - 25 + sqrt(25^2 - 8.058^2) = 8.166 mm,
    // so (30, 9) mm is outside and (30, 8.1) inside. (The wide part proper starts at 38.06 mm.)
    for (double x : {-30e-3, 30e-3}) {
        EXPECT_NEAR(full.half_width_m(x), 8.1657e-3, 1e-7);
        EXPECT_TRUE(full.contains(x, 8.1e-3)) << x;
        EXPECT_FALSE(full.contains(x, 9.0e-3)) << x;
    }
    EXPECT_FALSE(full.contains(57.6e-3, 0));
}

TEST(SpecimenTypeIV, ModelledLengthGripsAndGaugeMarks) {
    const auto s = tensile({{"shape", "astm-d6693-iv"}});
    ASSERT_GT(s.size(), 0u);
    const auto [xmin, xmax] = std::minmax_element(s.x.begin(), s.x.end());
    EXPECT_LE(*xmax, 34.5e-3 * (1 + 1e-9));  // 32 mm + 2.5 mm modelled grip (paper 2.2.1)
    EXPECT_GT(*xmax, 34.5e-3 - kD);
    EXPECT_GE(*xmin, -34.5e-3 * (1 + 1e-9));
    for (std::size_t k = 0; k < s.size(); ++k) {
        const auto expect = s.x[k] > 32e-3    ? gs::Tag::GripMoving
                            : s.x[k] < -32e-3 ? gs::Tag::GripFixed
                                              : gs::Tag::Free;
        ASSERT_EQ(s.tag[k], expect) << k;
        ASSERT_LE(std::abs(s.y[k]), 9.5e-3);
    }
    // Grip zone: 2.5 mm of a dumbbell whose half width runs 8.75 -> 9.25 mm there: ~ 2.5 x 18 mm^2 / cell.
    const double grip_spheres = 2.5e-3 * 2 * 9.0e-3 / kCell;
    EXPECT_NEAR(static_cast<double>(count_tag(s, gs::Tag::GripFixed)), grip_spheres, 0.05 * grip_spheres);
    EXPECT_EQ(count_tag(s, gs::Tag::GripFixed), count_tag(s, gs::Tag::GripMoving));
    EXPECT_DOUBLE_EQ(s.grip_separation, 64e-3);
    EXPECT_DOUBLE_EQ(s.gauge_length, 33e-3);
    EXPECT_DOUBLE_EQ(s.narrow_width, 6e-3);
    EXPECT_NEAR(s.gauge_mark_separation, 33e-3, 1e-9);
    for (auto k : s.gauge_mark_a) EXPECT_LE(std::abs(s.x[k] + 16.5e-3), kD / 2 * (1 + 1e-6));
    for (auto k : s.gauge_mark_b) EXPECT_LE(std::abs(s.x[k] - 16.5e-3), kD / 2 * (1 + 1e-6));
    // Each mark spans the narrow width: 6 mm / row pitch ~ 23 rows, one or two spheres per row.
    EXPECT_GE(s.gauge_mark_a.size(), 20u);
    EXPECT_EQ(s.gauge_mark_a.size(), s.gauge_mark_b.size());
    EXPECT_EQ(s.shape, "astm-d6693-iv");
    EXPECT_NEAR(s.nominal_thickness, kD, 1e-15);
}

TEST(SpecimenTypeIV, CountIsAreaOverCellAndRotationInvariant) {
    const auto s0 = tensile({{"shape", "astm-d6693-iv"}});
    const auto s90 = tensile({{"shape", "astm-d6693-iv"}, {"lattice_angle_deg", 90}});
    const auto s30 = tensile({{"shape", "astm-d6693-iv"}, {"lattice_angle_deg", 30}});
    // Area of the modelled dumbbell by quadrature of the half width (independent of the lattice).
    const gs::TypeIVOutline o(gs::TypeIVDimsMm{}, 1.0, 34.5e-3);
    double area = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) area += 2 * o.half_width_m(-34.5e-3 + (i + 0.5) * 69e-3 / n) * 69e-3 / n;
    const double expected = area / kCell;  // ~ 8,098
    for (const auto* s : {&s0, &s90, &s30})
        EXPECT_NEAR(static_cast<double>(s->size()), expected, 0.01 * expected);
    // Rotation changes only boundary sites: far less than the ~570 sites along the perimeter.
    EXPECT_LT(std::abs(static_cast<double>(s0.size()) - static_cast<double>(s90.size())), 100.0);
}

TEST(SpecimenTypeIV, ScaleShrinksTheOutlineNotTheSpheres) {
    const auto full = tensile({{"shape", "astm-d6693-iv"}});
    const auto quarter = tensile({{"shape", "astm-d6693-iv"}, {"scale", 0.25}});
    EXPECT_NEAR(static_cast<double>(quarter.size()), static_cast<double>(full.size()) / 16,
                0.08 * full.size() / 16);
    EXPECT_DOUBLE_EQ(quarter.sphere_diameter, kD);
    EXPECT_DOUBLE_EQ(quarter.gauge_length, 33e-3 / 4);
    EXPECT_DOUBLE_EQ(quarter.grip_separation, 64e-3 / 4);
    EXPECT_DOUBLE_EQ(quarter.narrow_width, 6e-3 / 4);
    EXPECT_NEAR(quarter.gauge_mark_separation, 33e-3 / 4, kD / 2);
    const auto xmax = *std::max_element(quarter.x.begin(), quarter.x.end());
    EXPECT_LE(xmax, (32e-3 + 2.5e-3) / 4 * (1 + 1e-9));
}

// ---- ASTM D4833 disc ----

TEST(SpecimenDisc, CountsMatchThePaperWithinHalfAPercent) {
    const auto one = puncture({{"shape", "astm-d4833-disc"}});
    const auto six = puncture({{"shape", "astm-d4833-disc"}, {"layers", 6}});
    std::printf("astm-d4833-disc: 1 layer %zu (paper 25,198), 6 layers %zu (paper 151,188)\n", one.size(),
                six.size());
    EXPECT_NEAR(static_cast<double>(one.size()), 25198.0, 0.005 * 25198);
    EXPECT_NEAR(static_cast<double>(six.size()), 151188.0, 0.005 * 151188);
    // 6 layers are not exactly 6 x 1 layer: HCP B layers are shifted by (e1 + e2)/3, so their sites meet the
    // circle differently; each A layer equals the 1-layer sheet, each B layer differs by boundary sites only.
    for (int l = 0; l < 6; l += 2) EXPECT_EQ(count_layer(six, l), one.size());
    for (int l = 1; l < 6; l += 2) EXPECT_NEAR(static_cast<double>(count_layer(six, l)), one.size(), 50.0);
    EXPECT_NEAR(static_cast<double>(one.size()), std::numbers::pi * 25e-3 * 25e-3 / kCell,
                0.002 * one.size());
}

TEST(SpecimenDisc, ClampedRingIsTheAnnulusOutsideTheOpening) {
    const auto s = puncture({{"shape", "astm-d4833-disc"}});
    for (std::size_t k = 0; k < s.size(); ++k) {
        const double r = std::hypot(s.x[k], s.y[k]);
        ASSERT_LE(r, 25e-3 * (1 + 1e-9));
        ASSERT_EQ(s.tag[k] == gs::Tag::Clamped, r > 22.5e-3) << k << " r=" << r;
    }
    const double annulus = std::numbers::pi * (25e-3 * 25e-3 - 22.5e-3 * 22.5e-3) / kCell;  // ~ 4,786
    EXPECT_NEAR(static_cast<double>(count_tag(s, gs::Tag::Clamped)), annulus, 0.01 * annulus);
    EXPECT_EQ(count_tag(s, gs::Tag::GripFixed) + count_tag(s, gs::Tag::GripMoving), 0u);
    EXPECT_DOUBLE_EQ(s.opening_radius, 22.5e-3);
    EXPECT_TRUE(s.gauge_mark_a.empty());
}

TEST(SpecimenDisc, ScaleQuarterGivesASixteenthAndRotationChangesLittle) {
    const auto full = puncture({{"shape", "astm-d4833-disc"}});
    const auto quarter = puncture({{"shape", "astm-d4833-disc"}, {"scale", 0.25}});
    EXPECT_NEAR(static_cast<double>(quarter.size()), full.size() / 16.0, 0.02 * full.size() / 16.0);
    EXPECT_DOUBLE_EQ(quarter.opening_radius, 22.5e-3 / 4);
    const auto rotated = puncture({{"shape", "astm-d4833-disc"}, {"lattice_angle_deg", 13}});
    EXPECT_NEAR(static_cast<double>(rotated.size()), full.size(), 0.002 * full.size());
    const auto custom =
        puncture({{"shape", "astm-d4833-disc"}, {"diameter_mm", 20}, {"opening_diameter_mm", 10}});
    EXPECT_NEAR(static_cast<double>(custom.size()), std::numbers::pi * 1e-4 / kCell, 0.01 * custom.size());
    EXPECT_DOUBLE_EQ(custom.opening_radius, 5e-3);
}

// ---- paper block ----

TEST(SpecimenPaperBlock, ReproducesThePaperCountsExactly) {
    const auto one = tensile({{"shape", "paper-block-d6693"}});
    const auto six = tensile({{"shape", "paper-block-d6693"}, {"layers", 6}});
    std::printf("paper-block-d6693: 1 layer %zu (paper 28,564), 6 layers %zu (paper 171,384)\n", one.size(),
                six.size());
    EXPECT_EQ(one.size(), 28564u);
    EXPECT_EQ(six.size(), 171384u);
    EXPECT_EQ(six.size(), 6 * one.size());
    // 74 rows of 386: count the distinct row ordinates of layer 0.
    std::vector<double> ys(one.y);
    std::sort(ys.begin(), ys.end());
    ys.erase(std::unique(ys.begin(), ys.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
             ys.end());
    EXPECT_EQ(ys.size(), 74u);
    EXPECT_DOUBLE_EQ(one.narrow_width, 74 * kD * std::sqrt(3.0) / 2);
    EXPECT_DOUBLE_EQ(one.grip_separation, 64e-3);
    EXPECT_NEAR(one.gauge_mark_separation, 33e-3, 1e-9);
    for (std::size_t k = 0; k < one.size(); ++k) {
        const auto expect = one.x[k] > 32e-3    ? gs::Tag::GripMoving
                            : one.x[k] < -32e-3 ? gs::Tag::GripFixed
                                                : gs::Tag::Free;
        ASSERT_EQ(one.tag[k], expect);
    }
    EXPECT_EQ(count_tag(one, gs::Tag::GripFixed), count_tag(one, gs::Tag::GripMoving));
}

// ---- rectangle ----

TEST(SpecimenRectangle, StripGripsAndMarks) {
    const auto s = tensile({{"shape", "rectangle"},
                            {"width_mm", 3},
                            {"length_mm", 12},
                            {"grip_length_mm", 2},
                            {"grip_length_modeled_mm", 1},
                            {"layers", 2},
                            {"nominal_thickness_mm", 0.5}});
    // length 12 with 2 mm grips, 1 mm of each modelled: x in [-5, 5] mm, grips beyond |x| = 4 mm.
    for (std::size_t k = 0; k < s.size(); ++k) {
        ASSERT_LE(std::abs(s.x[k]), 5e-3 * (1 + 1e-9));
        ASSERT_LE(std::abs(s.y[k]), 1.5e-3 * (1 + 1e-9));
        const auto expect = s.x[k] > 4e-3    ? gs::Tag::GripMoving
                            : s.x[k] < -4e-3 ? gs::Tag::GripFixed
                                             : gs::Tag::Free;
        ASSERT_EQ(s.tag[k], expect);
    }
    EXPECT_NEAR(static_cast<double>(count_layer(s, 0)), 10e-3 * 3e-3 / kCell, 0.08 * 10e-3 * 3e-3 / kCell);
    EXPECT_DOUBLE_EQ(s.grip_separation, 8e-3);
    EXPECT_DOUBLE_EQ(s.gauge_length, 8e-3);  // = grip separation: strain = grip travel / gauge length
    EXPECT_NEAR(s.gauge_mark_separation, 4e-3,
                kD / 2);  // marks at +-2 mm: the middle half of the free length
    EXPECT_DOUBLE_EQ(s.narrow_width, 3e-3);
    EXPECT_DOUBLE_EQ(s.nominal_thickness, 0.5e-3);
    EXPECT_EQ(s.layers, 2);
}

TEST(SpecimenRectangle, DefaultThicknessIsTheLatticeHeight) {
    const auto s = tensile({{"shape", "rectangle"}, {"layers", 6}});
    EXPECT_NEAR(s.nominal_thickness, kD + 5 * kD * std::sqrt(2.0 / 3.0), 1e-15);  // ~ 1.52 mm
    EXPECT_DOUBLE_EQ(s.narrow_width, 6e-3);
    EXPECT_DOUBLE_EQ(s.grip_separation, 30e-3);
}

TEST(SpecimenCounts, PrintAll) {
    // Prints the counts quoted in reports: ./specimen_shapes_test --gtest_filter=SpecimenCounts.*
    for (const char* shape : {"astm-d6693-iv", "paper-block-d6693", "rectangle", "astm-d4833-disc"}) {
        const std::string kind = std::string(shape) == "astm-d4833-disc" ? "puncture" : "tensile";
        for (int layers : {1, 6}) {
            const json j{{"shape", shape}, {"layers", layers}};
            const auto s = gs::build_specimen(kind, j);
            std::printf("%-18s layers %d: %7zu spheres %8zu bonds (estimate %zu)\n", shape, layers, s.size(),
                        s.bonds(), gs::estimate_particle_count(kind, j));
            EXPECT_NEAR(static_cast<double>(gs::estimate_particle_count(kind, j)), s.size(), 0.02 * s.size());
        }
    }
}
