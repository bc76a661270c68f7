#pragma once
// Hexagonal close-packed lattice of touching spheres clipped by an outline, and its bond list.
#include <cstddef>

#include "engine/specimen/outline.hpp"
#include "engine/specimen/specimen.hpp"

namespace gmdem::specimen {

struct LatticeSpec {
    double sphere_diameter_m = 0.3e-3;  // d: centre distance between touching spheres
    double lattice_angle_rad = 0;       // rows (lattice vector e1) at this angle from +x
    int layers = 1;                     // HCP layers stacked along +z, layer 0 at z = 0
    // In-plane position of the layer-0 site with lattice indices (0, 0) [m].
    double origin_x_m = 0, origin_y_m = 0;
};

// Sites: layer l, indices (i, j) at  origin + i e1 + j e2 + (l odd ? (e1 + e2) / 3 : 0),  z = l h_z, with
// e1 = d (cos a, sin a), e2 = d (cos(a + 60 deg), sin(a + 60 deg)) and h_z = d sqrt(2/3): ABAB stacking,
// each B site above the centroid of an A triangle, so every sphere touches 3 in each adjacent layer.
// Kept: sites whose centre outline.contains(). Order: row by row (j), within a row the layers in turn, along
// a row (i): a sphere's partners in the adjacent layers are then about a row away in index, not a layer (the
// fast kernels carry each bond's force to its partner through a ring of recent spheres, slot_layout.hpp,
// whose size is that distance, so it stays in cache).
// Bonds: every pair of touching sites (the six in-plane neighbours, three in each adjacent layer), each once
// as (lower index, higher index), sorted by (i, j); found from lattice indices, O(N).
// Fills x, y, z, radius, tag (all Free), layer, bond_i, bond_j, sphere_diameter, lattice_angle_rad, layers.
Specimen fill_hex_lattice(const Outline& outline, const LatticeSpec& spec);

// Interlayer spacing of HCP stacking: d sqrt(2/3).
double hcp_layer_spacing_m(double sphere_diameter_m);

// Area of one hexagonal lattice cell (one sphere per cell): sqrt(3)/2 d^2.
double hex_cell_area_m2(double sphere_diameter_m);

}  // namespace gmdem::specimen
