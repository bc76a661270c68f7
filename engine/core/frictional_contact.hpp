#pragma once
// Unbonded sphere-sphere contact: elastic in compression (eq. 2), incremental elastic shear (eq. 3)
// bounded by Coulomb friction Fs <= Fn tan(phi) (eq. 11 with no cohesion). No force in tension.
// Used for broken bonds that touch and for pairs that were never bonded.
#include <algorithm>
#include <cmath>

#include "engine/core/contact_kinematics.hpp"

namespace gmdem {

struct ContactForce {
    Vec3 on_a;      // force on sphere A [N]; sphere B gets -on_a
    double fn = 0;  // normal force, > 0 in compression [N]
    bool active = false;
};

// shear_force is the contact's history, already rotated into the current plane and incremented.
inline ContactForce frictional_contact_force(double kn, double tan_phi, Vec3& shear_force,
                                             const PairFrame& f) {
    ContactForce out;
    const double fn = kn * f.un;
    if (fn < 0) {  // lost contact: YADE erases the interaction; a new one starts with zero shear history
        shear_force = Vec3{};
        return out;
    }
    const double max_fs = std::max(0.0, fn * tan_phi);
    const double fs2 = norm2(shear_force);
    if (fs2 > max_fs * max_fs) shear_force *= (fs2 > 0 ? std::sqrt(max_fs * max_fs / fs2) : 0.0);
    out.on_a = -(f.n * fn) - shear_force;
    out.fn = fn;
    out.active = true;
    return out;
}

}  // namespace gmdem
