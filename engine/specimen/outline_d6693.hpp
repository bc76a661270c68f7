#pragma once
// ASTM D638 Type IV dumbbell as ASTM D6693 uses it, clipped to the modelled length (centre-inside outline).
#include "engine/specimen/outline.hpp"

namespace gmdem::specimen {

// Nominal Type IV dimensions [mm] (ASTM D638 Fig. 1, Type IV column) and the D6693 lengths.
struct TypeIVDimsMm {
    double narrow_width = 6;      // W
    double narrow_length = 33;    // L (also the D6693 yield gauge length)
    double overall_width = 19;    // WO
    double overall_length = 115;  // LO
    double fillet_radius = 14;    // R: arc tangent to the narrow section's edge
    double outer_radius = 25;     // RO: arc tangent to the wide tab's edge
    double grip_separation = 64;  // ASTM D6693: initial distance between the grips (grips of 25 mm each end)
    double gauge_length = 33;     // ASTM D6693: gauge length of the yield elongation
};

// Reverse-curve transition, derived here (D638 gives only R, RO, W, WO). In the quadrant x, y >= 0:
//   arc 1, radius R, centre (L/2, W/2 + R): tangent to the narrow edge y = W/2 at x = L/2, concave outward;
//   arc 2, radius RO, centre (x_w, WO/2 - RO): tangent to the wide edge y = WO/2 at x = x_w, convex;
// the arcs meet with a common tangent at angle t from the x axis. Their rises add up to the step in half
// width:
//   (R + RO)(1 - cos t) = (WO - W)/2  ->  cos t = 1 - (WO - W) / (2 (R + RO))  (= 5/6 for Type IV),
// arc 1 spans x in [L/2, L/2 + R sin t], arc 2 x in [L/2 + R sin t, x_w], x_w = L/2 + (R + RO) sin t
// (= 16.5 + 39 sqrt(11)/6 = 38.06 mm for Type IV: the wide part starts 38.06 mm from the centre, so the
// 64 mm grip separation puts the grips' inner edges (x = +-32 mm) on arc 2, where the half width is 8.75 mm).
class TypeIVOutline final : public Outline {
  public:
    // dims scaled by `scale`, converted to metres; x in [-half_length_m, +half_length_m] is kept
    // (the modelled length: grip separation / 2 + modelled grip length, itself scaled by the caller).
    TypeIVOutline(const TypeIVDimsMm& dims, double scale, double half_length_m);

    bool contains(double x_m, double y_m) const override;
    Box2 bounds() const override;

    // Half width of the dumbbell at abscissa x [m] (symmetric in x; beyond the overall length: 0).
    double half_width_m(double x_m) const;
    double transition_start_m() const { return x_n_; }  // end of the narrow section, L/2
    double arcs_meet_m() const { return x_t_; }         // where arc 1 hands over to arc 2
    double wide_start_m() const { return x_w_; }        // where the wide tab begins

  private:
    double w_ = 0, wo_ = 0, r_ = 0, ro_ = 0, x_n_ = 0, x_t_ = 0, x_w_ = 0, x_end_ = 0, half_length_ = 0;
};

}  // namespace gmdem::specimen
