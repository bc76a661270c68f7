// The D4833 probe as an analytic solid: its distance function against hand geometry, and spheres pushed
// by it never end up inside it, however fast it moves.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/probe.hpp"
#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

namespace {
const ProbeGeometry kProbe{4e-3, 0.8e-3, 0, 0};  // 8 mm diameter, 0.8 mm chamfer
}

TEST(ProbeGeometry, BelowTheFlatFace) {
    const auto d = probe_distance(kProbe, 0.0, {1e-3, 1e-3, -0.5e-3});
    EXPECT_NEAR(d.signed_distance, 0.5e-3, 1e-15);
    EXPECT_NEAR(d.outward.x, 0.0, 1e-12);
    EXPECT_NEAR(d.outward.y, 0.0, 1e-12);
    EXPECT_NEAR(d.outward.z, -1.0, 1e-12);
}

TEST(ProbeGeometry, BesideTheCylinder) {
    const auto d = probe_distance(kProbe, 0.0, {6e-3, 0, 5e-3});
    EXPECT_NEAR(d.signed_distance, 2e-3, 1e-15);
    EXPECT_NEAR(d.outward.x, 1.0, 1e-15);
}

TEST(ProbeGeometry, OffTheChamferAlongItsNormal) {
    // A point 1 mm out from the chamfer's midpoint along its 45-degree outward normal (1, -1)/sqrt(2).
    const double mid_r = 4e-3 - 0.4e-3, mid_h = 0.4e-3, s = 1e-3 / std::sqrt(2.0);
    const auto d = probe_distance(kProbe, 0.0, {mid_r + s, 0, mid_h - s});
    EXPECT_NEAR(d.signed_distance, 1e-3, 1e-12);
    EXPECT_NEAR(d.outward.x, 1 / std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(d.outward.z, -1 / std::sqrt(2.0), 1e-12);
}

TEST(ProbeGeometry, WithoutAChamferTheCornerIsSharp) {
    // chamfer 0, the rod YADE's facets build: below and outside the rim the nearest point is the rim itself,
    // so the distance is the hypotenuse to the corner and the normal points from the corner to the point.
    const ProbeGeometry sharp{4e-3, 0.0, 0, 0};
    const auto d = probe_distance(sharp, 0.0, {4e-3 + 0.3e-3, 0, -0.4e-3});
    EXPECT_NEAR(d.signed_distance, 0.5e-3, 1e-15);
    EXPECT_NEAR(d.outward.x, 0.6, 1e-12);
    EXPECT_NEAR(d.outward.z, -0.8, 1e-12);
    // Under the face right up to the rim the face is flat (with the 0.8 mm chamfer this point is off its
    // cone, 0.05 mm inside the rim).
    const auto f = probe_distance(sharp, 0.0, {0, 3.95e-3, -0.1e-3});
    EXPECT_NEAR(f.signed_distance, 0.1e-3, 1e-15);
    EXPECT_NEAR(f.outward.z, -1.0, 1e-12);
}

TEST(ProbeGeometry, InsideIsNegative) {
    const auto d = probe_distance(kProbe, 0.0, {0, 0, 0.2e-3});
    EXPECT_NEAR(d.signed_distance, -0.2e-3, 1e-15);
}

TEST(ProbeContact, PenaltyForceBalancesTheBond) {
    // One free sphere bonded below to a fixed sphere; the probe presses it down slowly. At rest, the probe's
    // penalty force k_p * overlap equals the bond's compression force Kn * un.
    const double r = 0.15e-3;
    specimen::Specimen s;
    add_sphere(s, 0, 0, 0, r, specimen::Tag::GripFixed);
    add_sphere(s, 0, 0, 2 * r, r, specimen::Tag::Free);
    add_bond(s, 0, 1);
    Material m = paper_material();
    SimulationOptions o;
    o.probe = true;
    o.probe_geometry = kProbe;
    o.local_damping = 0.8;
    PaperModel sim(m, s, o);
    sim.set_probe(3 * r, 0);
    sim.set_probe(3 * r, -1e-3);
    while (sim.probe_face_z() > 3 * r - 1e-6) sim.step();
    sim.set_probe(sim.probe_face_z(), 0);
    for (int i = 0; i < 20000; ++i) sim.step();
    const double kp = 2.0 * m.particle_modulus_Pa * r, kn = m.particle_modulus_Pa * r;
    // Springs in series: probe travel 1 um splits into the penalty overlap and the bond's compression.
    const double f_expected = 1e-6 / (1 / kp + 1 / kn);
    EXPECT_NEAR(sim.probe_force_z(), f_expected, 1e-3 * f_expected);
}

TEST(ProbeContact, NoSphereTunnelsIntoTheProbe) {
    // Two free bonded spheres under the probe; the probe comes down at 200 m/s with a penalty 100 times too
    // soft to stop them. They must be pushed ahead of it, never inside it.
    const double r = 0.15e-3;
    specimen::Specimen s;
    add_sphere(s, -r, 0, 0, r, specimen::Tag::Free);
    add_sphere(s, r, 0, 0, r, specimen::Tag::Free);
    add_bond(s, 0, 1);
    Material m = paper_material();
    SimulationOptions o;
    o.probe = true;
    o.probe_geometry = kProbe;
    o.probe_stiffness_factor = 0.02;
    PaperModel sim(m, s, o);
    sim.set_probe(r, -200.0);
    double worst = 1e300;
    for (int i = 0; i < 5000; ++i) {
        sim.step();
        for (int k = 0; k < 2; ++k) {
            const auto d = probe_distance(kProbe, sim.probe_face_z(), sim.particles().position(k));
            worst = std::min(worst, d.signed_distance);
        }
    }
    EXPECT_GE(worst, -1e-12);
    for (int k = 0; k < 2; ++k) EXPECT_LT(sim.particles().z[k], sim.probe_face_z());
}
