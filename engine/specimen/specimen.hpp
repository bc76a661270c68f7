#pragma once
// A specimen: sphere centres and radii, the initial bond list, and tags the protocols read.
// Pure geometry in SI units (metres); no physics here. Built by the generators in this folder.
#include <cstdint>
#include <string>
#include <vector>

namespace gmdem::specimen {

// What a particle is for; protocols map tags to boundary conditions.
enum class Tag : std::uint8_t {
    Free = 0,        // moves by Newton's law
    GripFixed = 1,   // tensile: inside the fixed grip (moves rigidly with it, speed 0)
    GripMoving = 2,  // tensile: inside the pulled grip (moves rigidly at the loading speed)
    Clamped = 3,     // puncture: outside the ring opening, held fixed by the clamp
};

struct Specimen {
    std::string shape;            // generator name, e.g. "astm-d6693-iv", "astm-d4833-disc", "rectangle"
    std::vector<double> x, y, z;  // sphere centres [m]; sheet in the x-y plane, layers stacked along +z
    std::vector<double> radius;   // [m]
    std::vector<Tag> tag;
    std::vector<std::uint8_t> layer;  // 0 = bottom layer
    // Bonds between initially touching spheres, each once, i < j, in lattice order (sorted by i, then j).
    std::vector<std::uint32_t> bond_i, bond_j;
    // Extensometer gauge marks (tensile): indices of the spheres whose mean x defines each mark.
    std::vector<std::uint32_t> gauge_mark_a, gauge_mark_b;
    // Nominal geometry the index metrics use [m].
    double sphere_diameter = 0;
    double nominal_thickness = 0;  // thickness the stress is computed on (user input or lattice height)
    double narrow_width = 0;       // tensile: width of the narrow section (force per width uses it)
    double gauge_length = 0;  // tensile: D6693 yield gauge length (33 mm scaled; rectangle: grip separation)
    double gauge_mark_separation = 0;  // tensile: initial distance between the gauge marks
    double grip_separation = 0;        // tensile: initial distance between the inner edges of the grips
    double opening_radius = 0;         // puncture: radius of the clamp's ring opening
    double lattice_angle_rad = 0;      // in-plane orientation of the hexagonal lattice's rows w.r.t. +x
    int layers = 1;

    std::size_t size() const { return x.size(); }
    std::size_t bonds() const { return bond_i.size(); }
};

}  // namespace gmdem::specimen
