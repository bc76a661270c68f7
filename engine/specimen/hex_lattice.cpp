// Hexagonal close-packed lattice clipped by an outline; bonds from lattice indices (see hex_lattice.hpp).
#include "engine/specimen/hex_lattice.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace gmdem::specimen {

double hcp_layer_spacing_m(double sphere_diameter_m) {
    // HCP: a sphere resting on three touching spheres sits d sqrt(2/3) above their plane.
    return sphere_diameter_m * std::sqrt(2.0 / 3.0);
}

double hex_cell_area_m2(double sphere_diameter_m) {
    // Rhombic cell of the triangular lattice: |e1 x e2| = d^2 sin(60 deg).
    return std::sqrt(3.0) / 2.0 * sphere_diameter_m * sphere_diameter_m;
}

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

struct IndexRange {
    long i0 = 0, i1 = -1, j0 = 0, j1 = -1;
    long ni() const { return i1 - i0 + 1; }
    long nj() const { return j1 - j0 + 1; }
};

}  // namespace

Specimen fill_hex_lattice(const Outline& outline, const LatticeSpec& spec) {
    const double d = spec.sphere_diameter_m;
    if (!(d > 0) || !std::isfinite(d)) throw std::invalid_argument("sphere diameter must be positive");
    if (spec.layers < 1 || spec.layers > 255) throw std::invalid_argument("layers must be in 1..255");
    const int layers = spec.layers;
    const double a = spec.lattice_angle_rad;
    const double e1x = d * std::cos(a), e1y = d * std::sin(a);
    const double e2x = d * std::cos(a + std::numbers::pi / 3), e2y = d * std::sin(a + std::numbers::pi / 3);
    const double bx = (e1x + e2x) / 3, by = (e1y + e2y) / 3;  // B-layer shift: centroid of an A triangle
    const double det = e1x * e2y - e1y * e2x;                 // = d^2 sin(60 deg) > 0
    const double hz = hcp_layer_spacing_m(d);

    // Lattice-index range covering the outline's box for both layer offsets (A and B), plus a margin.
    const Box2 box = outline.bounds();
    double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
    for (int off = 0; off < 2; ++off) {
        const double ox = spec.origin_x_m + (off ? bx : 0.0), oy = spec.origin_y_m + (off ? by : 0.0);
        for (double px : {box.xmin_m, box.xmax_m}) {
            for (double py : {box.ymin_m, box.ymax_m}) {
                const double rx = px - ox, ry = py - oy;
                const double u = (rx * e2y - ry * e2x) / det, v = (e1x * ry - e1y * rx) / det;
                umin = std::min(umin, u), umax = std::max(umax, u);
                vmin = std::min(vmin, v), vmax = std::max(vmax, v);
            }
        }
    }
    if (!std::isfinite(umin) || !std::isfinite(umax) || !std::isfinite(vmin) || !std::isfinite(vmax))
        throw std::invalid_argument("outline bounds are not finite");
    IndexRange r{static_cast<long>(std::floor(umin)) - 1, static_cast<long>(std::ceil(umax)) + 1,
                 static_cast<long>(std::floor(vmin)) - 1, static_cast<long>(std::ceil(vmax)) + 1};
    const double sites_per_layer = static_cast<double>(r.ni()) * static_cast<double>(r.nj());
    if (sites_per_layer * layers > 2.0e9)
        throw std::invalid_argument("specimen too large for the lattice index");

    // Site table: sphere index of (layer, i, j), or kNone outside the outline.
    const std::size_t ni = static_cast<std::size_t>(r.ni()), nj = static_cast<std::size_t>(r.nj());
    std::vector<std::uint32_t> site(static_cast<std::size_t>(layers) * ni * nj, kNone);
    auto slot = [&](int l, long i, long j) -> std::size_t {
        return (static_cast<std::size_t>(l) * nj + static_cast<std::size_t>(j - r.j0)) * ni +
               static_cast<std::size_t>(i - r.i0);
    };
    auto at = [&](int l, long i, long j) -> std::uint32_t {
        if (l < 0 || l >= layers || i < r.i0 || i > r.i1 || j < r.j0 || j > r.j1) return kNone;
        return site[slot(l, i, j)];
    };

    Specimen s;
    s.sphere_diameter = d;
    s.lattice_angle_rad = a;
    s.layers = layers;
    // Row by row, and within a row index j the layers in turn: a sphere's partners in the layer above are
    // then about one row ahead in index, not a whole layer (the fast kernels' force ring, slot_layout.hpp).
    for (long j = r.j0; j <= r.j1; ++j) {
        for (int l = 0; l < layers; ++l) {
            const bool b_layer = (l % 2) == 1;
            const double ox = spec.origin_x_m + (b_layer ? bx : 0.0),
                         oy = spec.origin_y_m + (b_layer ? by : 0.0);
            const double z = l * hz;
            for (long i = r.i0; i <= r.i1; ++i) {
                const double px = ox + static_cast<double>(i) * e1x + static_cast<double>(j) * e2x;
                const double py = oy + static_cast<double>(i) * e1y + static_cast<double>(j) * e2y;
                if (!outline.contains(px, py)) continue;
                if (s.x.size() >= kNone)
                    throw std::invalid_argument("specimen too large (sphere index overflow)");
                site[slot(l, i, j)] = static_cast<std::uint32_t>(s.x.size());
                s.x.push_back(px);
                s.y.push_back(py);
                s.z.push_back(z);
                s.layer.push_back(static_cast<std::uint8_t>(l));
            }
        }
    }
    const std::size_t n = s.x.size();
    s.radius.assign(n, d / 2);
    s.tag.assign(n, Tag::Free);

    // Bonds: each sphere's touching neighbours with a higher index, visiting spheres in index order, so the
    // list comes out sorted by (i, j).
    s.bond_i.reserve(6 * n);
    s.bond_j.reserve(6 * n);
    for (long j = r.j0; j <= r.j1; ++j) {
        for (int l = 0; l < layers; ++l) {
            const bool b_layer = (l % 2) == 1;
            for (long i = r.i0; i <= r.i1; ++i) {
                const std::uint32_t me = at(l, i, j);
                if (me == kNone) continue;
                // In-plane: the six neighbours (+-e1, +-e2, +-(e2 - e1)).
                std::array<std::uint32_t, 12> nb{at(l, i + 1, j), at(l, i, j + 1), at(l, i - 1, j + 1),
                                                 at(l, i - 1, j), at(l, i, j - 1), at(l, i + 1, j - 1)};
                // Adjacent layers (ABAB stacking, see header): an A site is a vertex of the triangles under
                // B(i,j), B(i-1,j), B(i,j-1); a B site lies over the A sites (i,j), (i+1,j), (i,j+1). Both
                // the layer above and the one below.
                if (!b_layer) {
                    nb[6] = at(l + 1, i, j), nb[7] = at(l + 1, i - 1, j), nb[8] = at(l + 1, i, j - 1);
                    nb[9] = at(l - 1, i, j), nb[10] = at(l - 1, i - 1, j), nb[11] = at(l - 1, i, j - 1);
                } else {
                    nb[6] = at(l + 1, i, j), nb[7] = at(l + 1, i + 1, j), nb[8] = at(l + 1, i, j + 1);
                    nb[9] = at(l - 1, i, j), nb[10] = at(l - 1, i + 1, j), nb[11] = at(l - 1, i, j + 1);
                }
                std::sort(nb.begin(), nb.end());
                for (std::uint32_t other : nb) {
                    if (other == kNone) break;
                    if (other <= me) continue;
                    s.bond_i.push_back(me);
                    s.bond_j.push_back(other);
                }
            }
        }
    }
    return s;
}

}  // namespace gmdem::specimen
