#pragma once
// A specimen outline in the sheet plane (x-y): a membership predicate on a sphere centre, applied to the
// infinite lattice. Convention for every outline in this folder: a sphere belongs to the specimen when its
// CENTRE lies inside the closed outline (not when the whole sphere does), so a specimen's sphere count is
// ~ area / hexagonal cell area and the outline's edges pass half a sphere outside the outermost centres.
namespace gmdem::specimen {

// Points within this relative distance of an edge count as inside, so lattice sites that fall exactly on
// an edge (e.g. x = +-L/2 on a lattice column) are kept on both sides alike instead of by round-off.
inline constexpr double kOutlineEdgeTol = 1e-9;

struct Box2 {
    double xmin_m = 0, xmax_m = 0, ymin_m = 0, ymax_m = 0;
};

class Outline {
  public:
    virtual ~Outline() = default;
    // True when the point (x, y) [m] is inside the closed outline (boundary included).
    virtual bool contains(double x_m, double y_m) const = 0;
    // Axis-aligned box holding the whole outline [m].
    virtual Box2 bounds() const = 0;
};

}  // namespace gmdem::specimen
