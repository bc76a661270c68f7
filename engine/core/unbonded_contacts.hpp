#pragma once
// Contacts between spheres that were never bonded (a sheet folding onto itself, fragments after
// rupture). Candidates come from a cell list with a Verlet skin, rebuilt only when some sphere may
// have moved half the skin; bonded pairs (intact or broken) are handled by the bond list and skipped.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "engine/core/contact_kinematics.hpp"
#include "engine/core/frictional_contact.hpp"
#include "engine/core/material.hpp"
#include "engine/core/particles.hpp"

namespace gmdem {

class UnbondedContacts {
public:
    void init(const Particles& p, const std::vector<std::uint32_t>& adj_offset, const std::vector<std::uint32_t>& adj,
              const std::vector<std::uint32_t>& bond_a, const std::vector<std::uint32_t>& bond_b, double kn_unit_radius,
              const Material& m) {
        adj_offset_ = &adj_offset;
        adj_ = &adj;
        bond_a_ = &bond_a;
        bond_b_ = &bond_b;
        r_max_ = 0;
        for (double r : p.radius) r_max_ = std::max(r_max_, r);
        skin_ = 0.3 * r_max_;
        kn_unit_ = kn_unit_radius;  // Kn of two spheres of radius 1 m (Kn scales with the radii, eq. 6)
        alpha_ = m.stiffness_ratio;
        tan_phi_ = std::tan(m.friction_angle_rad);
        ratchet_ = m.avoid_granular_ratcheting;
        pairs_.clear();
        used_skin_ = 1e300;  // force a build on the first step
    }

    double skin() const { return skin_; }
    double max_radius() const { return r_max_; }
    void advance(double max_displacement) { used_skin_ += max_displacement; }

    // Rebuilds the candidate list when some sphere may have moved half the skin; call before apply().
    void prepare(const Particles& p) {
        if (used_skin_ > 0.5 * skin_) rebuild(p);
    }

    // Adds the contact forces of the candidate pairs to p's forces (prepare() first).
    template <bool Rotations>
    void apply(Particles& p, double dt) {
        for (Pair& c : pairs_) {
            PairKinematics k;
            k.d = {p.x[c.b] - p.x[c.a], p.y[c.b] - p.y[c.a], p.z[c.b] - p.z[c.a]};
            k.dv = {p.vx[c.b] - p.vx[c.a], p.vy[c.b] - p.vy[c.a], p.vz[c.b] - p.vz[c.a]};
            k.ra = p.radius[c.a];
            k.rb = p.radius[c.b];
            k.avoid_granular_ratcheting = ratchet_;
            if (norm2(k.d) >= (k.ra + k.rb) * (k.ra + k.rb)) {
                c.shear = Vec3{};
                c.touching = false;
                continue;
            }
            if constexpr (Rotations) { k.wa = p.angular_velocity(c.a); k.wb = p.angular_velocity(c.b); }
            const PairFrame f = pair_frame<Rotations>(k, dt);
            const double kn = kn_of(k.ra, k.rb);
            if (c.touching) rotate_into_current_plane<Rotations>(c.shear, f);
            c.touching = true;
            c.shear -= f.dus * (alpha_ * kn);
            const ContactForce cf = frictional_contact_force(kn, tan_phi_, c.shear, f);
            if (!cf.active) { c.touching = false; continue; }
            p.fx[c.a] += cf.on_a.x; p.fy[c.a] += cf.on_a.y; p.fz[c.a] += cf.on_a.z;
            p.fx[c.b] -= cf.on_a.x; p.fy[c.b] -= cf.on_a.y; p.fz[c.b] -= cf.on_a.z;
            if constexpr (Rotations) {
                const Vec3 ta = cross(f.n, cf.on_a) * (k.ra - 0.5 * f.un);
                const Vec3 tb = cross(f.n, cf.on_a) * (k.rb - 0.5 * f.un);
                p.tx[c.a] += ta.x; p.ty[c.a] += ta.y; p.tz[c.a] += ta.z;
                p.tx[c.b] += tb.x; p.ty[c.b] += tb.y; p.tz[c.b] += tb.z;
            }
        }
    }

    double elastic_energy(const Particles& p) const {
        double e = 0;
        for (const Pair& c : pairs_) {
            if (!c.touching) continue;
            const double dist = norm(Vec3{p.x[c.b] - p.x[c.a], p.y[c.b] - p.y[c.a], p.z[c.b] - p.z[c.a]});
            const double kn = kn_of(p.radius[c.a], p.radius[c.b]);
            const double un = p.radius[c.a] + p.radius[c.b] - dist;
            if (un > 0) e += 0.5 * kn * un * un + (alpha_ > 0 ? 0.5 * norm2(c.shear) / (alpha_ * kn) : 0.0);
        }
        return e;
    }
    std::size_t candidate_pairs() const { return pairs_.size(); }
    // Both spheres of every candidate pair (with repeats).
    void collect_spheres(std::vector<std::uint32_t>& out) const {
        for (const Pair& c : pairs_) {
            out.push_back(c.a);
            out.push_back(c.b);
        }
    }
    std::size_t rebuilds() const { return rebuilds_; }

private:
    struct Pair {
        std::uint32_t a, b;
        Vec3 shear;
        bool touching = false;
    };
    std::vector<Pair> pairs_;
    const std::vector<std::uint32_t>* adj_offset_ = nullptr;
    const std::vector<std::uint32_t>* adj_ = nullptr;
    const std::vector<std::uint32_t>* bond_a_ = nullptr;
    const std::vector<std::uint32_t>* bond_b_ = nullptr;
    double r_max_ = 0, skin_ = 0, kn_unit_ = 0, alpha_ = 0, tan_phi_ = 0;
    bool ratchet_ = true;  // Material::avoid_granular_ratcheting
    double used_skin_ = 0;
    std::size_t rebuilds_ = 0;

    double kn_of(double ra, double rb) const { return kn_unit_ * (2 * ra * rb / (ra + rb)); }

    bool bonded(std::uint32_t a, std::uint32_t b) const {
        for (std::uint32_t e = (*adj_offset_)[a]; e < (*adj_offset_)[a + 1]; ++e) {
            const std::uint32_t k = (*adj_)[e] >> 1;
            const std::uint32_t other = ((*adj_)[e] & 1u) ? (*bond_a_)[k] : (*bond_b_)[k];
            if (other == b) return true;
        }
        return false;
    }

    void rebuild(const Particles& p) {
        ++rebuilds_;
        used_skin_ = 0;
        const std::size_t n = p.size();
        if (n == 0) return;
        const double cell = 2 * r_max_ + skin_;
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (std::size_t i = 0; i < n; ++i) {
            const double c[3] = {p.x[i], p.y[i], p.z[i]};
            for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], c[d]); hi[d] = std::max(hi[d], c[d]); }
        }
        long dims[3];
        for (int d = 0; d < 3; ++d) dims[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) / cell) + 1);
        auto cell_of = [&](std::size_t i, long out[3]) {
            const double c[3] = {p.x[i], p.y[i], p.z[i]};
            for (int d = 0; d < 3; ++d) out[d] = std::min(dims[d] - 1, static_cast<long>((c[d] - lo[d]) / cell));
        };
        // Hash only occupied cells: a thin sheet occupies few of its bounding box's cells.
        std::unordered_map<long, std::vector<std::uint32_t>> cells;
        cells.reserve(n);
        auto key = [&](long cx, long cy, long cz) { return (cz * dims[1] + cy) * dims[0] + cx; };
        for (std::size_t i = 0; i < n; ++i) {
            long c[3];
            cell_of(i, c);
            cells[key(c[0], c[1], c[2])].push_back(static_cast<std::uint32_t>(i));
        }
        std::vector<Pair> next;
        for (std::size_t i = 0; i < n; ++i) {
            long c[3];
            cell_of(i, c);
            for (long dz = -1; dz <= 1; ++dz)
                for (long dy = -1; dy <= 1; ++dy)
                    for (long dx = -1; dx <= 1; ++dx) {
                        const long cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
                        if (cx < 0 || cy < 0 || cz < 0 || cx >= dims[0] || cy >= dims[1] || cz >= dims[2]) continue;
                        auto it = cells.find(key(cx, cy, cz));
                        if (it == cells.end()) continue;
                        for (std::uint32_t j : it->second) {
                            if (j <= i) continue;
                            const double ddx = p.x[j] - p.x[i], ddy = p.y[j] - p.y[i], ddz = p.z[j] - p.z[i];
                            const double reach = p.radius[i] + p.radius[j] + skin_;
                            if (ddx * ddx + ddy * ddy + ddz * ddz > reach * reach) continue;
                            if (p.group[i] > 0 && p.group[i] == p.group[j]) continue;  // move rigidly together
                            if (bonded(static_cast<std::uint32_t>(i), j)) continue;
                            next.push_back(Pair{static_cast<std::uint32_t>(i), j, Vec3{}, false});
                        }
                    }
        }
        std::sort(next.begin(), next.end(), [](const Pair& u, const Pair& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });
        // Carry the shear history of pairs that stay candidates.
        std::size_t o = 0;
        for (Pair& q : next) {
            while (o < pairs_.size() && (pairs_[o].a < q.a || (pairs_[o].a == q.a && pairs_[o].b < q.b))) ++o;
            if (o < pairs_.size() && pairs_[o].a == q.a && pairs_[o].b == q.b) { q.shear = pairs_[o].shear; q.touching = pairs_[o].touching; }
        }
        pairs_ = std::move(next);
    }
};

}  // namespace gmdem
