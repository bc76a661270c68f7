#pragma once
// Boundary-condition tags and gauge marks on a built specimen (what the protocols read).
#include "engine/specimen/specimen.hpp"

namespace gmdem::specimen {

// Tensile grips: spheres with x < -inner_half_separation_m -> GripFixed, x > +inner_half_separation_m ->
// GripMoving (strictly beyond the grips' inner edges; a sphere on an edge stays Free). Sets grip_separation.
void tag_grips(Specimen& s, double inner_half_separation_m);

// Puncture clamp: spheres whose centre lies strictly outside the ring opening radius -> Clamped.
// Sets opening_radius.
void tag_clamped(Specimen& s, double opening_radius_m);

// Extensometer marks: every sphere (all layers) whose centre is within d/2 of x = mark_a_x_m (mark a) or
// x = mark_b_x_m (mark b). Sets gauge_mark_a/b and gauge_mark_separation = mean x of b - mean x of a.
void set_gauge_marks(Specimen& s, double mark_a_x_m, double mark_b_x_m);

}  // namespace gmdem::specimen
