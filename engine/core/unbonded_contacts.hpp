#pragma once
// Contacts between spheres that were never bonded (a sheet folding onto itself, fragments after
// rupture). Candidates come from a cell list with a Verlet skin, rebuilt only when some sphere may
// have moved half the skin; bonded pairs (intact or broken) are handled by the bond list and skipped.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/contact_kinematics.hpp"
#include "engine/core/frictional_contact.hpp"
#include "engine/core/material.hpp"
#include "engine/core/particles.hpp"

namespace gmdem {

class UnbondedContacts {
  public:
    void init(const Particles& p, const std::vector<std::uint32_t>& adj_offset,
              const std::vector<std::uint32_t>& adj, const std::vector<std::uint32_t>& bond_a,
              const std::vector<std::uint32_t>& bond_b, double kn_unit_radius, const Material& m) {
        adj_offset_ = &adj_offset;
        adj_ = &adj;
        bond_a_ = &bond_a;
        bond_b_ = &bond_b;
        r_max_ = 0;
        for (double r : p.radius) r_max_ = std::max(r_max_, r);
        kn_unit_ = kn_unit_radius;  // Kn of two spheres of radius 1 m (Kn scales with the radii, eq. 6)
        alpha_ = m.stiffness_ratio;
        tan_phi_ = std::tan(m.friction_angle_rad);
        ratchet_ = m.avoid_granular_ratcheting;
        // The skin is a matter of speed only (a candidate that does not touch carries no force and no
        // history): as wide as the initial packing allows without making its nearest unbonded neighbours
        // candidates, 0.8 of their smallest surface gap, within [0.3, 1] r_max. A wider skin means fewer
        // rebuilds (each time some sphere has moved half of it); a hexagonal sheet's unbonded neighbours sit
        // 1.46 r_max apart, a 6-layer stack's closer (some under 0.8 r_max: it gets a narrower skin).
        skin_ = kMaxSkin * r_max_;
        pairs_.clear();
        rebuild(p);
        double gap = kMaxSkin * r_max_ / 0.8;
        for (const Pair& c : pairs_) {
            const double dist = norm(Vec3{p.x[c.b] - p.x[c.a], p.y[c.b] - p.y[c.a], p.z[c.b] - p.z[c.a]});
            gap = std::min(gap, dist - p.radius[c.a] - p.radius[c.b]);
        }
        skin_ = std::clamp(0.8 * gap, kMinSkin * r_max_, kMaxSkin * r_max_);
        pairs_.clear();
        rebuilds_ = 0;
        keyed_.clear();  // nothing built with this skin yet: the first prepare() builds
        placed_.clear();
        used_skin_ = 1e300;
    }

    double skin() const { return skin_; }
    double max_radius() const { return r_max_; }
    void advance(double max_displacement) { used_skin_ += max_displacement; }

    // Rebuilds the candidate list when some sphere has moved half the skin since the last build (then no
    // pair can have closed by more than the skin); call before apply(). The sum of each step's largest
    // displacement bounds that from above; only when the bound passes half the skin are the true
    // displacements measured (a relaxation's back-and-forth sums to far more than it moves), and the list is
    // rebuilt only if they pass it too.
    void prepare(const Particles& p) {
        if (used_skin_ <= 0.5 * skin_) return;
        if (placed_.size() == p.size()) {  // placed_ holds the centres of the last build, in key order
            double moved2 = 0;
            for (std::size_t s = 0; s < placed_.size(); ++s) {
                const std::uint32_t i = keyed_[s].index;
                const double dx = p.x[i] - placed_[s].x, dy = p.y[i] - placed_[s].y,
                             dz = p.z[i] - placed_[s].z;
                moved2 = std::max(moved2, dx * dx + dy * dy + dz * dz);
            }
            used_skin_ = std::sqrt(moved2);
            if (used_skin_ <= 0.5 * skin_) return;
        }
        rebuild(p);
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
            if constexpr (Rotations) {
                k.wa = p.angular_velocity(c.a);
                k.wb = p.angular_velocity(c.b);
            }
            const PairFrame f = pair_frame<Rotations>(k, dt);
            const double kn = kn_of(k.ra, k.rb);
            if (c.touching) rotate_into_current_plane<Rotations>(c.shear, f);
            c.touching = true;
            c.shear -= f.dus * (alpha_ * kn);
            const ContactForce cf = frictional_contact_force(kn, tan_phi_, c.shear, f);
            if (!cf.active) {
                c.touching = false;
                continue;
            }
            p.fx[c.a] += cf.on_a.x;
            p.fy[c.a] += cf.on_a.y;
            p.fz[c.a] += cf.on_a.z;
            p.fx[c.b] -= cf.on_a.x;
            p.fy[c.b] -= cf.on_a.y;
            p.fz[c.b] -= cf.on_a.z;
            if constexpr (Rotations) {
                const Vec3 ta = cross(f.n, cf.on_a) * (k.ra - 0.5 * f.un);
                const Vec3 tb = cross(f.n, cf.on_a) * (k.rb - 0.5 * f.un);
                p.tx[c.a] += ta.x;
                p.ty[c.a] += ta.y;
                p.tz[c.a] += ta.z;
                p.tx[c.b] += tb.x;
                p.ty[c.b] += tb.y;
                p.tz[c.b] += tb.z;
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
    // Bytes held: the candidate pairs and the cell list kept between rebuilds.
    std::size_t memory_bytes() const {
        return pairs_.capacity() * sizeof(Pair) + keyed_.capacity() * sizeof(Keyed) +
               placed_.capacity() * sizeof(Placed);
    }
    // The candidate pairs (a < b, sorted), for tests.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> candidates() const {
        std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
        for (const Pair& c : pairs_) out.emplace_back(c.a, c.b);
        return out;
    }
    // Builds the candidate list now, whatever the displacement since the last build.
    void rebuild_now(const Particles& p) { rebuild(p); }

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
    static constexpr double kMinSkin = 0.3, kMaxSkin = 1.0;  // in units of r_max
    struct Keyed {
        std::uint64_t key;
        std::uint32_t index;
    };
    struct Placed {  // a sphere's centre and radius, in cell-key order (the search streams these)
        double x, y, z, r;
    };
    std::vector<Keyed> keyed_;    // the cell list of the last rebuild, kept to reuse its memory
    std::vector<Placed> placed_;  // placed_[s] is sphere keyed_[s].index at the last build

    double kn_of(double ra, double rb) const { return kn_unit_ * (2 * ra * rb / (ra + rb)); }

    // Keeps the pair of sorted entries s, q as a candidate (lower sphere index first) when the spheres are
    // within their radii plus the skin, not of one rigid group and not bonded.
    void consider(const Particles& p, std::size_t s, std::size_t q, std::vector<Pair>& next) const {
        const Placed &u = placed_[s], &v = placed_[q];
        const double ddx = v.x - u.x, ddy = v.y - u.y, ddz = v.z - u.z;
        const double reach = u.r + v.r + skin_;
        if (ddx * ddx + ddy * ddy + ddz * ddz > reach * reach) return;
        const std::uint32_t i = std::min(keyed_[s].index, keyed_[q].index),
                            j = std::max(keyed_[s].index, keyed_[q].index);
        if (p.group[i] > 0 && p.group[i] == p.group[j]) return;  // move rigidly together
        if (bonded(i, j)) return;
        next.push_back(Pair{i, j, Vec3{}, false});
    }

    bool bonded(std::uint32_t a, std::uint32_t b) const {
        for (std::uint32_t e = (*adj_offset_)[a]; e < (*adj_offset_)[a + 1]; ++e) {
            const std::uint32_t k = (*adj_)[e] >> 1;
            const std::uint32_t other = ((*adj_)[e] & 1u) ? (*bond_a_)[k] : (*bond_b_)[k];
            if (other == b) return true;
        }
        return false;
    }

    // Cell list by sorting: each sphere's cell (edge 2 r_max + skin, one empty cell of margin on every side)
    // has a key (z, y, x major to minor); spheres sorted by key, each occupied cell is one run of the sorted
    // array, and the rows (dz, dy) of its 3 x 3 x 3 neighbourhood are runs of 3 consecutive keys, found by
    // cursors that only move forward as the cells are visited in key order: O(n) after the sort, no hashing.
    void rebuild(const Particles& p) {
        ++rebuilds_;
        used_skin_ = 0;
        const std::size_t n = p.size();
        if (n == 0) return;
        const double cell = 2 * r_max_ + skin_;
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (std::size_t i = 0; i < n; ++i) {
            const double c[3] = {p.x[i], p.y[i], p.z[i]};
            for (int d = 0; d < 3; ++d) {
                lo[d] = std::min(lo[d], c[d]);
                hi[d] = std::max(hi[d], c[d]);
            }
        }
        std::uint64_t dims[3];
        for (int d = 0; d < 3; ++d)
            dims[d] = static_cast<std::uint64_t>(std::max(0.0, std::floor((hi[d] - lo[d]) / cell))) +
                      3;  // + margin
        const std::uint64_t row = dims[0], plane = dims[0] * dims[1];
        keyed_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const auto cx = static_cast<std::uint64_t>((p.x[i] - lo[0]) / cell) + 1;
            const auto cy = static_cast<std::uint64_t>((p.y[i] - lo[1]) / cell) + 1;
            const auto cz = static_cast<std::uint64_t>((p.z[i] - lo[2]) / cell) + 1;
            keyed_[i] = {(cz * dims[1] + cy) * row + cx, static_cast<std::uint32_t>(i)};
        }
        // Lattice numbering keeps the keys nearly sorted already.
        std::sort(keyed_.begin(), keyed_.end(), [](const Keyed& u, const Keyed& v) {
            return u.key != v.key ? u.key < v.key : u.index < v.index;
        });
        placed_.resize(n);
        for (std::size_t s = 0; s < n; ++s) {
            const std::uint32_t i = keyed_[s].index;
            placed_[s] = {p.x[i], p.y[i], p.z[i], p.radius[i]};
        }
        std::vector<Pair> next;
        // Each unordered pair once: within a cell, and from a cell to the 13 of its 26 neighbours with a
        // larger key (the next cell of its row, and the rows (dz, dy) = (0, 1), (1, -1), (1, 0), (1, 1)).
        constexpr int kRows[4][2] = {{0, 1}, {1, -1}, {1, 0}, {1, 1}};
        std::size_t cursor[4] = {};
        for (std::size_t begin = 0; begin < n;) {
            const std::uint64_t k = keyed_[begin].key;
            std::size_t end = begin + 1;
            while (end < n && keyed_[end].key == k) ++end;
            for (std::size_t s = begin; s < end; ++s)
                for (std::size_t q = s + 1; q < end; ++q) consider(p, s, q, next);
            for (std::size_t q = end; q < n && keyed_[q].key == k + 1; ++q)
                for (std::size_t s = begin; s < end; ++s) consider(p, s, q, next);
            for (int r = 0; r < 4; ++r) {
                // Keys (row centre) - 1 .. + 1; the margin keeps (dx, dy, dz) -> offset one-to-one.
                const std::uint64_t first =
                    k + static_cast<std::uint64_t>(kRows[r][0]) * plane +
                    static_cast<std::uint64_t>(static_cast<std::int64_t>(kRows[r][1]) *
                                               static_cast<std::int64_t>(row)) -
                    1;
                std::size_t& c = cursor[r];
                while (c < n && keyed_[c].key < first) ++c;
                for (std::size_t q = c; q < n && keyed_[q].key <= first + 2; ++q)
                    for (std::size_t s = begin; s < end; ++s) consider(p, s, q, next);
            }
            begin = end;
        }
        std::sort(next.begin(), next.end(),
                  [](const Pair& u, const Pair& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });
        // Carry the shear history of pairs that stay candidates.
        std::size_t o = 0;
        for (Pair& q : next) {
            while (o < pairs_.size() && (pairs_[o].a < q.a || (pairs_[o].a == q.a && pairs_[o].b < q.b))) ++o;
            if (o < pairs_.size() && pairs_[o].a == q.a && pairs_[o].b == q.b) {
                q.shear = pairs_[o].shear;
                q.touching = pairs_[o].touching;
            }
        }
        pairs_ = std::move(next);
    }
};

}  // namespace gmdem
