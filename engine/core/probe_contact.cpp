#include "engine/core/probe_contact.hpp"

#include <algorithm>
#include <cmath>

namespace gmdem {

void ProbeContact::prepare(const Particles& p, const UnbondedContacts& contacts, double dt,
                           double max_speed) {
    if (skin_used_ + std::abs(state_.face_z - face_at_build_) > 0.5 * contacts.skin())
        rebuild_candidates(p, contacts, dt);
    skin_used_ += max_speed * dt;
}

void ProbeContact::rebuild_candidates(const Particles& p, const UnbondedContacts& contacts, double dt) {
    candidates_.clear();
    ++builds_;
    const double r_max = contacts.max_radius();
    const double skin = contacts.skin() + 2 * std::abs(state_.velocity_z) * dt;  // + one step of probe travel
    const double reach = state_.geometry.radius_m + r_max + skin;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double dx = p.x[i] - state_.geometry.axis_x, dy = p.y[i] - state_.geometry.axis_y;
        if (dx * dx + dy * dy > reach * reach) continue;
        if (p.z[i] < state_.face_z - r_max - skin - 0.5 * skin) continue;
        candidates_.push_back(static_cast<std::uint32_t>(i));
    }
    skin_used_ = 0;
    face_at_build_ = state_.face_z;
}

bool ProbeContact::force_on(const Particles& p, std::uint32_t i, Vec3& f, double& energy) const {
    if (p.group[i] > 0) return false;
    // A centre more than its radius below the face plane is farther than that from the whole rod (every
    // surface point is at or above the plane), and so is the computed distance: skip it without computing
    // it (the margin covers the rounding of h^2). Exactly the spheres the full test would skip.
    if (state_.face_z - p.z[i] > p.radius[i] * (1 + 1e-9)) return false;
    const Vec3 c{p.x[i], p.y[i], p.z[i]};
    const ProbeDistance pd = probe_distance(state_.geometry, state_.face_z, c);
    const double r = p.radius[i];
    const double overlap = r - pd.signed_distance;
    if (overlap <= 0) return false;
    const double fn = state_.stiffness_N_m * overlap;  // penalty spring along the surface normal
    f = pd.outward * fn;
    if (state_.tan_phi > 0) {
        // Friction without history: viscous-regularised Coulomb opposing the tangential slip velocity.
        Vec3 v_rel{p.vx[i], p.vy[i], p.vz[i] - state_.velocity_z};
        Vec3 vt = v_rel - pd.outward * dot(v_rel, pd.outward);
        const double vtn = norm(vt);
        if (vtn > 0) f -= vt * (state_.tan_phi * fn / vtn);
    }
    energy = 0.5 * fn * overlap;
    return true;
}

void ProbeContact::apply(Particles& p) {
    double fz = 0, energy = 0;
    for (std::uint32_t i : candidates_) {
        Vec3 f;
        double e = 0;
        if (!force_on(p, i, f, e)) continue;
        p.fx[i] += f.x;
        p.fy[i] += f.y;
        p.fz[i] += f.z;
        fz -= f.z;
        energy += e;
    }
    state_.force_z = fz;  // > 0 when the spheres push the probe up (it pushes them down)
    energy_J_ = energy;
}

void ProbeContact::advance(Particles& p, double dt) {
    state_.face_z += state_.velocity_z * dt;
    keep_out(p);
}

// The penalty alone cannot promise that no sphere tunnels through however hard it is pushed.
void ProbeContact::keep_out(Particles& p) {
    for (std::uint32_t i : candidates_) {
        if (p.group[i] > 0) continue;
        if (p.z[i] < state_.face_z) continue;  // below the face plane (h < 0): outside the rod
        const Vec3 c{p.x[i], p.y[i], p.z[i]};
        const ProbeDistance pd = probe_distance(state_.geometry, state_.face_z, c);
        if (pd.signed_distance >= 0) continue;
        const Vec3 q = c + pd.outward * (-pd.signed_distance);
        p.x[i] = q.x;
        p.y[i] = q.y;
        p.z[i] = q.z;
        const Vec3 v_rel{p.vx[i], p.vy[i], p.vz[i] - state_.velocity_z};
        const double vn = dot(v_rel, pd.outward);
        if (vn < 0) {
            p.vx[i] -= vn * pd.outward.x;
            p.vy[i] -= vn * pd.outward.y;
            p.vz[i] -= vn * pd.outward.z;
        }
    }
}

void ProbeContact::init_pass_arrays(std::size_t n_pad) {
    pass_flag_.assign(n_pad, 0);
    pass_fx_.assign(n_pad, 0);
    pass_fy_.assign(n_pad, 0);
    pass_fz_.assign(n_pad, 0);
}

void ProbeContact::select_pass_spheres(const Particles& p, const std::vector<std::uint8_t>& deferred_flag) {
    for (std::uint32_t i : pass_flagged_) {
        pass_flag_[i] = 0;
        pass_fx_[i] = pass_fy_[i] = pass_fz_[i] = 0;
    }
    pass_flagged_.clear();
    if (!state_.present) return;
    candidate_force_.assign(candidates_.size(), Vec3{});
    candidate_energy_.assign(candidates_.size(), 0);
    candidate_touches_.assign(candidates_.size(), 0);
    for (std::uint32_t i : candidates_)
        if (p.group[i] == 0 && !deferred_flag[i]) {
            pass_flag_[i] = 1;
            pass_flagged_.push_back(i);
        }
}

void ProbeContact::forces_of(const Particles& p, std::size_t i0, std::size_t i1) {
    auto lo = std::lower_bound(candidates_.begin(), candidates_.end(), static_cast<std::uint32_t>(i0));
    auto hi = std::lower_bound(lo, candidates_.end(), static_cast<std::uint32_t>(std::min(i1, p.size())));
    for (auto it = lo; it != hi; ++it) {
        const std::size_t k = static_cast<std::size_t>(it - candidates_.begin());
        const std::uint32_t i = *it;
        Vec3 f;
        double e = 0;
        candidate_touches_[k] = force_on(p, i, f, e) ? 1 : 0;
        candidate_force_[k] = candidate_touches_[k] ? f : Vec3{};
        candidate_energy_[k] = e;
        if (pass_flag_[i]) {
            pass_fx_[i] = candidate_force_[k].x;
            pass_fy_[i] = candidate_force_[k].y;
            pass_fz_[i] = candidate_force_[k].z;
        }
    }
}

void ProbeContact::finish_forces(Particles& p) {
    double fz = 0, energy = 0;
    for (std::size_t k = 0; k < candidates_.size(); ++k) {
        if (!candidate_touches_[k]) continue;
        const std::uint32_t i = candidates_[k];
        const Vec3& f = candidate_force_[k];
        if (!pass_flag_[i]) {
            p.fx[i] += f.x;
            p.fy[i] += f.y;
            p.fz[i] += f.z;
        }
        fz -= f.z;
        energy += candidate_energy_[k];
    }
    state_.force_z = fz;
    energy_J_ = energy;
}

}  // namespace gmdem
