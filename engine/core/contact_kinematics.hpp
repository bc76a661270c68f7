#pragma once
// Geometry of one sphere pair at the current step, as YADE's ScGeom/ScGeom6D computes it:
// normal n from A to B, penetration un = rA + rB - |d| (eq. 1, positive in compression), the rotation
// of the tangent plane since the last step and the tangential displacement increment.
//
// The shear increment follows YADE 2023.02a ScGeom::getIncidentVel. With avoidGranularRatcheting (YADE's
// default, Ig2_Sphere_Sphere_ScGeom) the translational relative velocity is scaled by
// alpha = (rA + rB) / (rA + rB - un) = (rA + rB) / |d| and the rotational lever arms are the radii
// (McNamara et al. 2008, doi:10.1103/PhysRevE.77.031304); without it the velocities are those of the
// contact point, lever arms r - un/2.
#include <cmath>

#include "engine/core/vec3.hpp"

namespace gmdem {

struct PairKinematics {
    Vec3 d;                 // x_B - x_A [m]
    Vec3 dv;                // v_B - v_A [m/s], the velocity that moved the pair during the last step
    Vec3 wa, wb;            // angular velocities [rad/s] (zero when rotations are blocked)
    double ra = 0, rb = 0;  // radii [m]
    bool avoid_granular_ratcheting = true;  // YADE's Ig2_Sphere_Sphere_ScGeom flag, default true
};

struct PairFrame {
    Vec3 n;           // unit normal A -> B
    double dist = 0;  // |d|
    double un = 0;    // penetration depth rA + rB - |d| (eq. 1)
    Vec3 n_prev;      // normal at the previous step
    Vec3 dus;         // tangential (shear) displacement increment over this step [m] (eq. 3)
    Vec3 twist_axis;  // dt/2 (n.(wA + wB)) n: spin of the tangent plane about n (ScGeom::precompute)
};

// Leapfrog positions satisfy x_n = x_{n-1} + v_{n-1/2} dt, so the previous normal is recovered from the
// current velocities instead of being stored: d_prev = d - dv dt.
template <bool Rotations>
[[gnu::always_inline]] inline PairFrame pair_frame(const PairKinematics& k, double dt) {
    PairFrame f;
    f.dist = norm(k.d);
    const double inv_dist = 1.0 / f.dist;
    f.n = k.d * inv_dist;  // one division, three products
    f.un = k.ra + k.rb - f.dist;
    const Vec3 d_prev = k.d - k.dv * dt;
    f.n_prev = d_prev * (1.0 / norm(d_prev));
    // ScGeom::getIncidentVel: alpha = (rA + rB) / |d| with avoidGranularRatcheting, else 1 (exact: x * 1 =
    // x).
    const double alpha = k.avoid_granular_ratcheting ? (k.ra + k.rb) * inv_dist : 1.0;
    Vec3 rel_v = k.dv * alpha;
    if constexpr (Rotations) {
        if (k.avoid_granular_ratcheting) {  // lever arms rA, rB along +-n
            rel_v = (rel_v + cross(k.wb, f.n * -k.rb)) - cross(k.wa, f.n * k.ra);
        } else {  // contact-point velocities, lever arms (r - un/2) along +-n
            const Vec3 c_a = f.n * (k.ra - 0.5 * f.un);
            const Vec3 c_b = f.n * -(k.rb - 0.5 * f.un);
            rel_v = (rel_v + cross(k.wb, c_b)) - cross(k.wa, c_a);
        }
        f.twist_axis = f.n * (0.5 * dt * dot(f.n, k.wa + k.wb));
    }
    const Vec3 rel_vt = rel_v - f.n * dot(f.n, rel_v);
    f.dus = rel_vt * dt;
    return f;
}

// ScGeom::rotate: carry a tangential vector (shear force, moment) into the current tangent plane:
// first the tilt of the normal (n_prev x n), then the twist about n.
template <bool Rotations>
inline void rotate_into_current_plane(Vec3& v, const PairFrame& f) {
    v -= cross(v, cross(f.n_prev, f.n));
    if constexpr (Rotations) v -= cross(v, f.twist_axis);
}

}  // namespace gmdem
