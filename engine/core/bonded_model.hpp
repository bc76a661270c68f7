#pragma once
// A bonded-sphere system advanced by explicit leapfrog (YADE NewtonIntegrator semantics), compiled for one
// bond law (no virtual call per bond) and for rotations on or off.
//
// One step, from positions x_n and velocities v_{n-1/2}:
//   1. bond kernel: each bond's force into a per-bond buffer (parallel over bonds);
//   2. gather: each particle sums its bonds' forces in a fixed order (parallel over particles), so the
//      result is bit-identical for any thread count;
//   3. unbonded contacts and the probe, serially in a fixed order;
//   4. integration with Cundall local damping: v_{n+1/2} = v_{n-1/2} + a dt, x_{n+1} = x_n + v_{n+1/2} dt;
//      kinematic groups move at their prescribed velocity.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include <omp.h>

#include "engine/core/bond_status.hpp"
#include "engine/core/contact_kinematics.hpp"
#include "engine/core/material.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/probe.hpp"
#include "engine/core/unbonded_contacts.hpp"

namespace gmdem {

struct Integration {
    double local_damping = 0.2;         // Cundall non-viscous damping coefficient (YADE default 0.2)
    double viscous_damping_per_s = 0;   // mass-proportional viscous damping: f -= c m v
    double dt = 0;                      // [s]
};

struct ProbeState {
    bool present = false;
    ProbeGeometry geometry;
    double face_z = 0;           // [m]
    double velocity_z = 0;       // [m/s]
    double stiffness_N_m = 0;    // penalty stiffness
    double tan_phi = 0;          // probe-sphere friction
    double force_z = 0;          // force the spheres exert on the probe along z at the last step [N]
    double ks_N_m = 0;           // tangential penalty stiffness (friction only)
};

template <class Law, bool Rotations>
class BondedModel {
public:
    using Constants = typename Law::Constants;
    using State = typename Law::State;

    Particles p;
    std::vector<std::uint32_t> bond_a, bond_b;
    std::vector<Constants> bond_c;
    std::vector<State> bond_s;
    Integration integ;
    ProbeState probe;
    std::vector<Vec3> group_velocity;   // prescribed velocity per kinematic group (index 0 unused)
    std::vector<Vec3> group_force;      // force the bonds exert on each group at the last step [N]
    double time_s = 0;
    std::uint64_t step_count = 0;
    std::uint64_t broken_bonds = 0;
    double external_work_J = 0;       // work done by the boundaries (grips, clamp, probe)
    double damping_dissipation_J = 0; // not tracked per component; derived by energy balance when needed
    double max_speed = 0;             // max |v| of the last step [m/s]
    double max_utilization = 0;       // largest load / strength of any intact bond at the last step

    void init(const Material& m, int groups) {
        const std::size_t n = p.size(), nb = bond_a.size();
        bond_c.resize(nb);
        bond_s.assign(nb, State{});
        bool uniform = true;
        for (std::size_t k = 0; k < nb; ++k) {
            bond_c[k] = Law::constants(m, p.radius[bond_a[k]], p.radius[bond_b[k]], p.position(bond_b[k]) - p.position(bond_a[k]));
            uniform = uniform && bond_c[k] == bond_c[0];
        }
        // Equal spheres of one material share their constants: keep one copy (stride 0), saving bandwidth.
        if (uniform && nb > 0) bond_c.resize(1);
        c_stride = uniform ? 0 : 1;
        fbx.assign(nb, 0); fby.assign(nb, 0); fbz.assign(nb, 0);
        if constexpr (Rotations) {
            tax.assign(nb, 0); tay.assign(nb, 0); taz.assign(nb, 0);
            tbx.assign(nb, 0); tby.assign(nb, 0); tbz.assign(nb, 0);
        }
        // CSR: for each particle, its bonds in ascending bond order, with the side it is on.
        adj_offset.assign(n + 1, 0);
        for (std::size_t k = 0; k < nb; ++k) { ++adj_offset[bond_a[k] + 1]; ++adj_offset[bond_b[k] + 1]; }
        for (std::size_t i = 0; i < n; ++i) adj_offset[i + 1] += adj_offset[i];
        adj.assign(2 * nb, 0);
        std::vector<std::uint32_t> fill(adj_offset.begin(), adj_offset.end() - 1);
        for (std::size_t k = 0; k < nb; ++k) {
            adj[fill[bond_a[k]]++] = static_cast<std::uint32_t>(k << 1);
            adj[fill[bond_b[k]]++] = static_cast<std::uint32_t>((k << 1) | 1u);
        }
        group_velocity.assign(static_cast<std::size_t>(groups) + 1, Vec3{});
        group_force.assign(static_cast<std::size_t>(groups) + 1, Vec3{});
        group_members.assign(static_cast<std::size_t>(groups) + 1, {});
        for (std::size_t i = 0; i < n; ++i)
            if (p.group[i] > 0) group_members.at(p.group[i]).push_back(static_cast<std::uint32_t>(i));
        contacts.init(p, adj_offset, adj, bond_a, bond_b, Law::constants(m, 1, 1, Vec3{}).kn, m);  // no direction: the isotropic mean
        contact_material = m;
    }

    // Critical time step of the explicit scheme, bounded with Gershgorin's theorem on the stiffness matrix:
    // lambda_max <= max_i 2 sum_j k_ij / m_i, dt_crit = 2 / sqrt(lambda_max). Includes the probe penalty.
    double critical_timestep() const {
        bool any_free = false;
        for (std::size_t i = 0; i < p.size(); ++i) any_free = any_free || p.group[i] == 0;
        double lam = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (any_free && p.group[i] > 0) continue;  // kinematic spheres set no stability limit
            double k_trans = probe.present ? probe.stiffness_N_m : 0.0, k_rot = 0;
            for (std::uint32_t e = adj_offset[i]; e < adj_offset[i + 1]; ++e) {
                const Constants& c = constants(adj[e] >> 1);
                k_trans += std::max(c.kn, c.ks);
                if constexpr (Rotations) {
                    const double r = p.radius[i];
                    k_rot += c.ks * r * r + c.kr + c.ktw;
                }
            }
            lam = std::max(lam, 2.0 * k_trans * p.inv_mass[i]);
            if constexpr (Rotations) lam = std::max(lam, 2.0 * k_rot * p.inv_inertia[i]);
        }
        return lam > 0 ? 2.0 / std::sqrt(lam) : std::numeric_limits<double>::infinity();
    }

    // Bytes of engine state: particle arrays, bond list, constants, states, force buffers, adjacency.
    std::size_t memory_bytes() const {
        auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
        std::size_t b = 0;
        for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.fx, &p.fy, &p.fz, &p.wx, &p.wy, &p.wz, &p.tx,
                              &p.ty, &p.tz, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia, &p.x0, &p.y0, &p.z0})
            b += bytes(*v);
        b += bytes(p.group) + bytes(bond_a) + bytes(bond_b) + bytes(bond_c) + bytes(bond_s);
        for (const auto* v : {&fbx, &fby, &fbz, &tax, &tay, &taz, &tbx, &tby, &tbz}) b += bytes(*v);
        return b + bytes(adj_offset) + bytes(adj);
    }

    const Constants& constants(std::size_t k) const { return bond_c[k * c_stride]; }

    void step() {
        const double dt = integ.dt;
        const std::size_t nb = bond_a.size(), n = p.size();
        std::uint64_t broke_now = 0;
        double util = 0;
#pragma omp parallel if (nb + n > 20000)
        {
#pragma omp for schedule(static) reduction(+ : broke_now) reduction(max : util)
            for (std::size_t k = 0; k < nb; ++k) {
                const std::uint32_t a = bond_a[k], b = bond_b[k];
                PairKinematics kin;
                kin.d = {p.x[b] - p.x[a], p.y[b] - p.y[a], p.z[b] - p.z[a]};
                kin.dv = {p.vx[b] - p.vx[a], p.vy[b] - p.vy[a], p.vz[b] - p.vz[a]};
                kin.ra = p.radius[a];
                kin.rb = p.radius[b];
                if constexpr (Rotations) {
                    kin.wa = p.angular_velocity(a);
                    kin.wb = p.angular_velocity(b);
                }
                const auto out = Law::template compute<Rotations>(bond_c[k * c_stride], bond_s[k], kin, dt);
                fbx[k] = out.force_on_a.x; fby[k] = out.force_on_a.y; fbz[k] = out.force_on_a.z;
                if constexpr (Rotations) {
                    // Torques of the contact force about each centre (lever r - un/2 along n), plus moments.
                    const double dist = norm(kin.d);
                    const Vec3 nrm = kin.d / dist;
                    const double un = kin.ra + kin.rb - dist;
                    const Vec3 ta = cross(nrm, out.force_on_a) * (kin.ra - 0.5 * un) - out.moment_on_b;
                    const Vec3 tb = cross(nrm, out.force_on_a) * (kin.rb - 0.5 * un) + out.moment_on_b;
                    tax[k] = ta.x; tay[k] = ta.y; taz[k] = ta.z;
                    tbx[k] = tb.x; tby[k] = tb.y; tbz[k] = tb.z;
                }
                broke_now += out.broke_now ? 1 : 0;
                util = std::max(util, out.utilization_sq);
            }
#pragma omp for schedule(static)
            for (std::size_t i = 0; i < n; ++i) {
                double sx = 0, sy = 0, sz = 0, qx = 0, qy = 0, qz = 0;
                for (std::uint32_t e = adj_offset[i]; e < adj_offset[i + 1]; ++e) {
                    const std::uint32_t k = adj[e] >> 1;
                    if ((adj[e] & 1u) == 0) {
                        sx += fbx[k]; sy += fby[k]; sz += fbz[k];
                        if constexpr (Rotations) { qx += tax[k]; qy += tay[k]; qz += taz[k]; }
                    } else {
                        sx -= fbx[k]; sy -= fby[k]; sz -= fbz[k];
                        if constexpr (Rotations) { qx += tbx[k]; qy += tby[k]; qz += tbz[k]; }
                    }
                }
                p.fx[i] = sx; p.fy[i] = sy; p.fz[i] = sz;
                if constexpr (Rotations) { p.tx[i] = qx; p.ty[i] = qy; p.tz[i] = qz; }
            }
        }
        broken_bonds += broke_now;
        max_utilization = std::sqrt(util);
        contacts.template apply<Rotations>(p, dt);
        if (probe.present) apply_probe();
        // Reaction of each kinematic group, summed in a fixed order.
        for (std::size_t g = 1; g < group_members.size(); ++g) {
            Vec3 s;
            for (std::uint32_t i : group_members[g]) s += Vec3{p.fx[i], p.fy[i], p.fz[i]};
            group_force[g] = s;
            // The machine holds the group against the bonds: it applies -s and does work -s . v dt.
            external_work_J -= dot(s, group_velocity[g]) * dt;
        }
        if (probe.present) external_work_J += -probe.force_z * probe.velocity_z * dt;
        integrate();
        if (probe.present) {
            probe.face_z += probe.velocity_z * dt;
            keep_out_of_probe();
        }
        time_s += dt;
        ++step_count;
        contacts.advance(max_speed * dt);
    }

    double kinetic_energy() const {
        double e = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (p.group[i] > 0) continue;
            e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
            if constexpr (Rotations)
                e += 0.5 / p.inv_inertia[i] * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
        }
        return e;
    }

    double elastic_energy() const {
        double e = 0;
        for (std::size_t k = 0; k < bond_a.size(); ++k) {
            const std::uint32_t a = bond_a[k], b = bond_b[k];
            const double dist = norm(Vec3{p.x[b] - p.x[a], p.y[b] - p.y[a], p.z[b] - p.z[a]});
            const double un = p.radius[a] + p.radius[b] - dist;
            const State& s = bond_s[k];
            if (s.status != BondStatus::Bonded && un < 0) continue;
            e += Law::elastic_energy(constants(k), s, constants(k).kn * un);
        }
        return e + contacts.elastic_energy(p) + probe_energy_J;
    }

    // Normal force of bond k at the current positions (> 0 in compression) and its shear force magnitude.
    double bond_normal_force(std::size_t k) const {
        const std::uint32_t a = bond_a[k], b = bond_b[k];
        if (bond_s[k].status == BondStatus::Separated) return 0;
        const double dist = norm(Vec3{p.x[b] - p.x[a], p.y[b] - p.y[a], p.z[b] - p.z[a]});
        const double fn = constants(k).kn * (p.radius[a] + p.radius[b] - dist);
        return (bond_s[k].status == BondStatus::Touching && fn < 0) ? 0 : fn;
    }
    double bond_shear_force(std::size_t k) const { return norm(bond_s[k].shear_force); }

    // Sum of bond forces acting across a plane x = x_cut (bonds with one end on each side), as the
    // tensile force transmitted through a section; positive when the section is in tension.
    double section_force_x(double x_cut) const {
        double s = 0;
        for (std::size_t k = 0; k < bond_a.size(); ++k) {
            const std::uint32_t a = bond_a[k], b = bond_b[k];
            const bool a_left = p.x[a] < x_cut, b_left = p.x[b] < x_cut;
            if (a_left == b_left) continue;
            s += a_left ? fbx[k] : -fbx[k];
        }
        return s;
    }

private:
    std::size_t c_stride = 1;
    std::vector<double> fbx, fby, fbz, tax, tay, taz, tbx, tby, tbz;
    std::vector<std::uint32_t> adj_offset, adj;
    std::vector<std::vector<std::uint32_t>> group_members;
    UnbondedContacts contacts;
    Material contact_material;
    double probe_energy_J = 0;
    std::vector<std::uint32_t> probe_candidates;
    double probe_skin_used = 1e300;
    double probe_face_at_build = 0;

    void rebuild_probe_candidates() {
        probe_candidates.clear();
        const double r_max = contacts.max_radius();
        const double skin = contacts.skin() + 2 * std::abs(probe.velocity_z) * integ.dt;  // + one step of probe travel
        const double reach = probe.geometry.radius_m + r_max + skin;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const double dx = p.x[i] - probe.geometry.axis_x, dy = p.y[i] - probe.geometry.axis_y;
            if (dx * dx + dy * dy > reach * reach) continue;
            if (p.z[i] < probe.face_z - r_max - skin - 0.5 * skin) continue;
            probe_candidates.push_back(static_cast<std::uint32_t>(i));
        }
        probe_skin_used = 0;
        probe_face_at_build = probe.face_z;
    }

    void apply_probe() {
        // Rebuild the candidate list when the probe or any sphere may have moved half the skin.
        if (probe_skin_used + std::abs(probe.face_z - probe_face_at_build) > 0.5 * contacts.skin())
            rebuild_probe_candidates();
        probe_skin_used += max_speed * integ.dt;
        double fz = 0, energy = 0;
        for (std::uint32_t i : probe_candidates) {
            if (p.group[i] > 0) continue;
            const Vec3 c{p.x[i], p.y[i], p.z[i]};
            const ProbeDistance pd = probe_distance(probe.geometry, probe.face_z, c);
            const double r = p.radius[i];
            const double overlap = r - pd.signed_distance;
            if (overlap <= 0) continue;
            const double fn = probe.stiffness_N_m * overlap;  // penalty spring along the surface normal
            Vec3 f = pd.outward * fn;
            if (probe.tan_phi > 0) {
                // Friction without history: viscous-regularised Coulomb opposing the tangential slip velocity.
                Vec3 v_rel{p.vx[i], p.vy[i], p.vz[i] - probe.velocity_z};
                Vec3 vt = v_rel - pd.outward * dot(v_rel, pd.outward);
                const double vtn = norm(vt);
                if (vtn > 0) f -= vt * (probe.tan_phi * fn / vtn);
            }
            p.fx[i] += f.x; p.fy[i] += f.y; p.fz[i] += f.z;
            fz -= f.z;
            energy += 0.5 * fn * overlap;
        }
        probe.force_z = fz;  // > 0 when the spheres push the probe up (it pushes them down)
        probe_energy_J = energy;
    }

    // A centre that ended a step inside the rod is put back on its surface and loses its inward velocity, so
    // no sphere can tunnel through however hard it is pushed (the penalty alone cannot promise that).
    void keep_out_of_probe() {
        for (std::uint32_t i : probe_candidates) {
            if (p.group[i] > 0) continue;
            const Vec3 c{p.x[i], p.y[i], p.z[i]};
            const ProbeDistance pd = probe_distance(probe.geometry, probe.face_z, c);
            if (pd.signed_distance >= 0) continue;
            const Vec3 q = c + pd.outward * (-pd.signed_distance);
            p.x[i] = q.x; p.y[i] = q.y; p.z[i] = q.z;
            const Vec3 v_rel{p.vx[i], p.vy[i], p.vz[i] - probe.velocity_z};
            const double vn = dot(v_rel, pd.outward);
            if (vn < 0) { p.vx[i] -= vn * pd.outward.x; p.vy[i] -= vn * pd.outward.y; p.vz[i] -= vn * pd.outward.z; }
        }
    }

    void integrate() {
        const double dt = integ.dt, lambda = integ.local_damping, c_visc = integ.viscous_damping_per_s;
        const std::size_t n = p.size();
        double vmax2 = 0;
        auto damp = [&](double a, double v) {  // YADE NewtonIntegrator::cundallDamping2nd
            const double s = a * (v + 0.5 * dt * a);
            const double sign = static_cast<double>(s > 0) - static_cast<double>(s < 0);  // branch-free sign
            return a * (1 - lambda * sign);
        };
#pragma omp parallel for schedule(static) reduction(max : vmax2) if (n > 20000)
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint8_t g = p.group[i];
            if (g == 0) {
                const double im = p.inv_mass[i];
                double ax = p.fx[i] * im - c_visc * p.vx[i];
                double ay = p.fy[i] * im - c_visc * p.vy[i];
                double az = p.fz[i] * im - c_visc * p.vz[i];
                if (lambda != 0) { ax = damp(ax, p.vx[i]); ay = damp(ay, p.vy[i]); az = damp(az, p.vz[i]); }
                p.vx[i] += ax * dt; p.vy[i] += ay * dt; p.vz[i] += az * dt;
                if constexpr (Rotations) {
                    const double ii = p.inv_inertia[i];
                    double bx = p.tx[i] * ii - c_visc * p.wx[i];
                    double by = p.ty[i] * ii - c_visc * p.wy[i];
                    double bz = p.tz[i] * ii - c_visc * p.wz[i];
                    if (lambda != 0) { bx = damp(bx, p.wx[i]); by = damp(by, p.wy[i]); bz = damp(bz, p.wz[i]); }
                    p.wx[i] += bx * dt; p.wy[i] += by * dt; p.wz[i] += bz * dt;
                }
            } else {
                const Vec3& v = group_velocity[g];
                p.vx[i] = v.x; p.vy[i] = v.y; p.vz[i] = v.z;
                if constexpr (Rotations) { p.wx[i] = 0; p.wy[i] = 0; p.wz[i] = 0; }
            }
            p.x[i] += p.vx[i] * dt; p.y[i] += p.vy[i] * dt; p.z[i] += p.vz[i] * dt;
            vmax2 = std::max(vmax2, p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
        }
        max_speed = std::sqrt(vmax2);
    }
};

}  // namespace gmdem
