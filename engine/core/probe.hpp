#pragma once
// ASTM D4833 puncture probe as an analytic rigid body: a solid steel rod of diameter D with a flat end and a
// 45-degree chamfer of size c, axis along z, flat face at z = face_z, moving along -z. Spheres touch it
// through a penalty spring normal to the closest point of its surface (frictionless by default, Coulomb
// otherwise).
#include <algorithm>
#include <cmath>

#include "engine/core/vec3.hpp"

namespace gmdem {

struct ProbeGeometry {
    double radius_m = 4e-3;     // D/2 (ASTM D4833: 8 mm diameter)
    double chamfer_m = 0.8e-3;  // 45-degree chamfer leg
    double axis_x = 0, axis_y = 0;
};

// Signed distance from a point to the probe's surface (negative inside) and the outward unit normal at
// the closest surface point. The solid is convex (flat face, cone frustum, cylinder extending to +z), so
// for points inside, the nearest face's distance is the exact signed distance.
struct ProbeDistance {
    double signed_distance = 0;  // [m]
    Vec3 outward;                // unit vector
};

inline ProbeDistance probe_distance(const ProbeGeometry& g, double face_z, const Vec3& p) {
    const double dx = p.x - g.axis_x, dy = p.y - g.axis_y;
    const double rho = std::sqrt(dx * dx + dy * dy);
    const double h = p.z - face_z;  // height above the face (inside the rod's length when h > 0)
    const double er_x = rho > 0 ? dx / rho : 1.0, er_y = rho > 0 ? dy / rho : 0.0;
    const double r_face = g.radius_m - g.chamfer_m;
    // Work in the (rho, h) half-plane. Profile vertices: (0,0) -> (r_face,0) -> (R, c) -> (R, +inf).
    auto to3d = [&](double nr, double nh) { return Vec3{nr * er_x, nr * er_y, nh}; };
    const double inv_sqrt2 = 1.0 / std::sqrt(2.0);
    // Inside test: h >= 0, rho <= r_face + h (chamfer line), rho <= R.
    const double d_face = h;                                  // distance inside from the face plane
    const double d_chamfer = (r_face + h - rho) * inv_sqrt2;  // from the chamfer line (normal (1,-1)/sqrt2)
    const double d_side = g.radius_m - rho;                   // from the cylinder
    if (d_face >= 0 && d_chamfer >= 0 && d_side >= 0) {
        ProbeDistance out;
        if (d_face <= d_chamfer && d_face <= d_side) {
            out.signed_distance = -d_face;
            out.outward = {0, 0, -1};
        } else if (d_chamfer <= d_side) {
            out.signed_distance = -d_chamfer;
            out.outward = to3d(inv_sqrt2, -inv_sqrt2);
        } else {
            out.signed_distance = -d_side;
            out.outward = to3d(1, 0);
        }
        return out;
    }
    // Outside: closest point on the three boundary segments.
    auto closest_on_segment = [](double ar, double ah, double br, double bh, double pr, double ph, double& qr,
                                 double& qh) {
        const double sr = br - ar, sh = bh - ah;
        const double len2 = sr * sr + sh * sh;
        double t = len2 > 0 ? ((pr - ar) * sr + (ph - ah) * sh) / len2 : 0.0;
        t = std::clamp(t, 0.0, 1.0);
        qr = ar + t * sr;
        qh = ah + t * sh;
    };
    double best = 1e300, qr_best = 0, qh_best = 0;
    auto consider = [&](double qr, double qh) {
        const double d2 = (rho - qr) * (rho - qr) + (h - qh) * (h - qh);
        if (d2 < best) {
            best = d2;
            qr_best = qr;
            qh_best = qh;
        }
    };
    double qr, qh;
    closest_on_segment(0, 0, r_face, 0, rho, h, qr, qh);
    consider(qr, qh);
    closest_on_segment(r_face, 0, g.radius_m, g.chamfer_m, rho, h, qr, qh);
    consider(qr, qh);
    consider(g.radius_m, std::max(h, g.chamfer_m));  // cylinder side, semi-infinite upwards
    ProbeDistance out;
    out.signed_distance = std::sqrt(best);
    const double nr = rho - qr_best, nh = h - qh_best;
    const double nlen = std::sqrt(nr * nr + nh * nh);
    out.outward = nlen > 0 ? to3d(nr / nlen, nh / nlen) : Vec3{0, 0, -1};
    return out;
}

}  // namespace gmdem
