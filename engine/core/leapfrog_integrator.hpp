#pragma once
// Explicit leapfrog with Cundall local damping, one sphere at a time (YADE NewtonIntegrator semantics):
//   v_{n+1/2} = v_{n-1/2} + a dt,  x_{n+1} = x_n + v_{n+1/2} dt,  a = f/m - c v damped by (1 - lambda sgn);
// spheres of a kinematic group move at its prescribed velocity. The AVX-512 sum-and-integrate sweep
// (bond_kernel_avx512.cpp) does the same arithmetic 8 spheres at a time.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/particles.hpp"
#include "engine/core/vec3.hpp"

namespace gmdem {

struct Integration {
    double local_damping = 0.2;        // Cundall non-viscous damping coefficient (YADE default 0.2)
    double viscous_damping_per_s = 0;  // mass-proportional viscous damping: f -= c m v
    double dt = 0;                     // [s]
};

// Advances sphere i by one step from its force (and torque) sums; returns its |v|^2.
template <bool Rotations>
inline double integrate_sphere(Particles& p, const Integration& integ,
                               const std::vector<Vec3>& group_velocity, std::size_t i) {
    const double dt = integ.dt, lambda = integ.local_damping, c_visc = integ.viscous_damping_per_s;
    auto damp = [&](double a, double v) {  // YADE NewtonIntegrator::cundallDamping2nd
        const double s = a * (v + 0.5 * dt * a);
        const double sign = static_cast<double>(s > 0) - static_cast<double>(s < 0);  // branch-free sign
        return a * (1 - lambda * sign);
    };
    const std::uint8_t g = p.group[i];
    if (g == 0) {
        const double im = p.inv_mass[i];
        double ax = p.fx[i] * im - c_visc * p.vx[i];
        double ay = p.fy[i] * im - c_visc * p.vy[i];
        double az = p.fz[i] * im - c_visc * p.vz[i];
        if (lambda != 0) {
            ax = damp(ax, p.vx[i]);
            ay = damp(ay, p.vy[i]);
            az = damp(az, p.vz[i]);
        }
        p.vx[i] += ax * dt;
        p.vy[i] += ay * dt;
        p.vz[i] += az * dt;
        if constexpr (Rotations) {
            const double ii = p.inv_inertia[i];
            double bx = p.tx[i] * ii - c_visc * p.wx[i];
            double by = p.ty[i] * ii - c_visc * p.wy[i];
            double bz = p.tz[i] * ii - c_visc * p.wz[i];
            if (lambda != 0) {
                bx = damp(bx, p.wx[i]);
                by = damp(by, p.wy[i]);
                bz = damp(bz, p.wz[i]);
            }
            p.wx[i] += bx * dt;
            p.wy[i] += by * dt;
            p.wz[i] += bz * dt;
        }
    } else {
        const Vec3& v = group_velocity[g];
        p.vx[i] = v.x;
        p.vy[i] = v.y;
        p.vz[i] = v.z;
        if constexpr (Rotations) {
            p.wx[i] = 0;
            p.wy[i] = 0;
            p.wz[i] = 0;
        }
    }
    p.x[i] += p.vx[i] * dt;
    p.y[i] += p.vy[i] * dt;
    p.z[i] += p.vz[i] * dt;
    return p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
}

}  // namespace gmdem
