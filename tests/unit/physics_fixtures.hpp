#pragma once
// Small hand-built specimens for the physics tests (independent of the specimen generators).
#include <cmath>
#include <numbers>

#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/material.hpp"
#include "engine/core/simulation_impl.hpp"
#include "engine/specimen/specimen.hpp"

namespace gmdem::testing {

inline Material paper_material() {
    Material m;  // the paper's Table 3
    m.particle_modulus_Pa = 3.0e9;
    m.density_kg_m3 = 940;
    m.friction_angle_rad = 0;
    m.stiffness_ratio = 0.3;
    m.normal_cohesion_Pa = 1.0e9;
    m.shear_cohesion_Pa = 1.0e9;
    return m;
}

inline void add_sphere(specimen::Specimen& s, double x, double y, double z, double r, specimen::Tag tag) {
    s.x.push_back(x);
    s.y.push_back(y);
    s.z.push_back(z);
    s.radius.push_back(r);
    s.tag.push_back(tag);
    s.layer.push_back(0);
}

inline void add_bond(specimen::Specimen& s, std::uint32_t i, std::uint32_t j) {
    s.bond_i.push_back(std::min(i, j));
    s.bond_j.push_back(std::max(i, j));
}

// Two touching spheres along x: A (index 0) held fixed, B (index 1) driven kinematically.
inline specimen::Specimen two_spheres(double r) {
    specimen::Specimen s;
    add_sphere(s, 0, 0, 0, r, specimen::Tag::GripFixed);
    add_sphere(s, 2 * r, 0, 0, r, specimen::Tag::GripMoving);
    add_bond(s, 0, 1);
    return s;
}

using PaperModel = SimulationImpl<CohesiveBrittleLaw<false>, false>;

}  // namespace gmdem::testing
