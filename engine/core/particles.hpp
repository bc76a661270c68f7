#pragma once
// Particle state as structure of arrays (SI units). Positions, velocities and forces are separate
// arrays so the bond kernel streams them and the integrator vectorises.
#include <cstdint>
#include <vector>

#include "engine/core/vec3.hpp"

namespace gmdem {

struct Particles {
    std::vector<double> x, y, z;      // position [m]
    std::vector<double> vx, vy, vz;   // velocity [m/s] (leapfrog: at t - dt/2 while forces are computed)
    std::vector<double> fx, fy, fz;   // force [N]
    std::vector<double> wx, wy, wz;   // angular velocity [rad/s] (only with rotations)
    std::vector<double> tx, ty, tz;   // torque [N m] (only with rotations)
    std::vector<double> radius;       // [m]
    std::vector<double> mass;         // [kg], after any mass scaling
    std::vector<double> inv_mass;     // [1/kg]
    std::vector<double> inv_inertia;  // [1/(kg m^2)], solid sphere I = 2/5 m r^2
    // Kinematic group: 0 = free (Newton), g > 0 = moves with the prescribed velocity of group g.
    std::vector<std::uint8_t> group;
    // Initial positions, for displacements and snapshots.
    std::vector<double> x0, y0, z0;

    std::size_t size() const { return x.size(); }
    Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
    Vec3 velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
    Vec3 angular_velocity(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }

    // rotations = false leaves the angular velocity and torque arrays empty (nothing reads them then).
    void resize(std::size_t n, bool rotations = true) {
        for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz, &radius, &mass, &inv_mass, &inv_inertia,
                        &x0, &y0, &z0})
            v->assign(n, 0.0);
        for (auto* v : {&wx, &wy, &wz, &tx, &ty, &tz}) v->assign(rotations ? n : 0, 0.0);
        group.assign(n, 0);
    }
};

}  // namespace gmdem
