#pragma once
// The paper's bond law, as YADE's CohFrictMat / CohFrictPhys / Law2_ScGeom6D_CohFrictPhys_CohesionMoment
// with fragile = True: linear normal and incremental shear springs (eqs. 2-6), strength limits in tension
// Fn <= Cn A (eq. 10) and shear Fs <= Fn tan(phi) + Cs A (eq. 11); a bond that exceeds either breaks for good
// and its spheres then interact only by elastic compression and friction (frictional_contact.hpp).
// With Moments, incremental bending and twisting moments (eqs. 7-9) are carried and can break the bond.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <type_traits>

#include "engine/core/bond_status.hpp"
#include "engine/core/contact_kinematics.hpp"
#include "engine/core/frictional_contact.hpp"
#include "engine/core/material.hpp"

namespace gmdem {

template <bool Moments>
struct CohesiveBrittleLaw {
    static constexpr const char* name = Moments ? "cohesive-brittle+moments" : "cohesive-brittle";

    // Per-bond constants, computed once from the material and the two radii.
    struct Constants {
        double kn = 0, ks = 0;          // [N/m]
        double kr = 0, ktw = 0;         // [N m/rad]
        double fn_max = 0, fs_max = 0;  // [N]  Cn A, Cs A
        double mr_max = 0, mt_max = 0;  // [N m] rolling/twisting strengths
        double tan_phi = 0;
        bool operator==(const Constants&) const = default;
    };
    struct NoMoments {};
    // The bond's moment on B [N m], incremental (eqs. 7-8): YADE's moment_bending + moment_twist, one vector.
    // Its twisting part is its component along n, its bending part the rest (twist_of, bending_of).
    struct WithMoments {
        Vec3 moment;
    };
    // The shear history alone for the paper's law (32 bytes), plus the moments when they are carried.
    struct State : std::conditional_t<Moments, WithMoments, NoMoments> {
        Vec3 shear_force;  // [N], the incremental shear history (eq. 3)
        BondStatus status = BondStatus::Bonded;
    };
    struct Output {
        Vec3 force_on_a;            // sphere B gets the opposite
        Vec3 moment_on_b;           // the bond moment (bending + twisting); sphere A gets the opposite
        double utilization_sq = 0;  // intact bond: (largest of -Fn / (Cn A) and Fs / (Fn tan(phi) + Cs A))^2
        bool broke_now = false;
    };

    // initial_direction (x_B - x_A at creation) is for orientation-dependent laws; this law is isotropic.
    static Constants constants(const Material& m, double ra, double rb, const Vec3& /*initial_direction*/) {
        Constants c;
        const double ka = 2.0 * m.particle_modulus_Pa * ra, kb = 2.0 * m.particle_modulus_Pa * rb;
        c.kn = ka * kb / (ka + kb);       // eq. 6
        c.ks = m.stiffness_ratio * c.kn;  // K_T = alpha K_N
        const double rmean = 0.5 * (ra + rb);
        c.kr = m.rolling_stiffness_beta * rmean * rmean * c.ks;  // eq. 9
        c.ktw = m.twisting_stiffness_beta * rmean * rmean * c.ks;
        const double rmin = std::min(ra, rb);
        const double area = (m.adhesion_area == AdhesionArea::Paper ? std::numbers::pi : 1.0) * rmin * rmin;
        c.fn_max = m.normal_cohesion_Pa * area;  // eq. 10
        c.fs_max = m.shear_cohesion_Pa * area;   // eq. 11
        // YADE 2023: rolling strength (r/4) Cn A, twisting (r/2) Cs A (beam-like circular section).
        c.mr_max = 0.25 * rmin * c.fn_max;
        c.mt_max = 0.5 * rmin * c.fs_max;
        c.tan_phi = std::tan(m.friction_angle_rad);
        return c;
    }

    // Inlined into every kernel loop (reference_kernel.hpp, slot_kernel_scalar.hpp): a call per bond costs
    // more than the law.
    template <bool Rotations>
    [[gnu::always_inline]] static Output compute(const Constants& c, State& s, const PairKinematics& k,
                                                 double dt) {
        Output out;
        const PairFrame f = pair_frame<Rotations>(k, dt);
        if (s.status == BondStatus::Separated) {
            if (f.un < 0) return out;
            s.status = BondStatus::Touching;  // a fresh frictional contact: zero shear history
            s.shear_force = Vec3{};
        }
        rotate_into_current_plane<Rotations>(s.shear_force, f);
        s.shear_force -= f.dus * c.ks;  // eq. 3
        const double fn = c.kn * f.un;  // eq. 2, > 0 in compression
        if (s.status == BondStatus::Bonded) {
            if constexpr (Moments) update_moments<Rotations>(c, s, k, f, dt);
            bool breaks = -fn > c.fn_max;  // eq. 10, tension only
            if (!breaks) {
                const double max_fs = std::max(0.0, c.fs_max + fn * c.tan_phi);  // eq. 11
                breaks = norm2(s.shear_force) > max_fs * max_fs;
            }
            if constexpr (Moments) {
                const double twist = twist_of(s.moment, f.n);
                if (!breaks && c.mr_max > 0)
                    breaks = norm2(bending_of(s.moment, f.n, twist)) > c.mr_max * c.mr_max;
                if (!breaks && c.mt_max > 0) breaks = twist * twist > c.mt_max * c.mt_max;
            }
            if (!breaks) {
                const double max_fs = c.fs_max + fn * c.tan_phi;
                const double un_sq = (fn < 0 && c.fn_max > 0) ? (fn * fn) / (c.fn_max * c.fn_max) : 0.0;
                const double us_sq = max_fs > 0 ? norm2(s.shear_force) / (max_fs * max_fs) : 0.0;
                out.utilization_sq = std::max(un_sq, us_sq);
                out.force_on_a = -(f.n * fn) - s.shear_force;
                if constexpr (Moments) out.moment_on_b = s.moment;
                return out;
            }
            out.broke_now = true;
            if constexpr (Moments) s.moment = Vec3{};
            if (f.un < 0) {  // apart: the interaction disappears this step
                s.status = BondStatus::Separated;
                s.shear_force = Vec3{};
                return out;
            }
            s.status = BondStatus::Touching;
        }
        const ContactForce cf = frictional_contact_force(c.kn, c.tan_phi, s.shear_force, f);
        if (!cf.active) {
            s.status = BondStatus::Separated;
            return out;
        }
        out.force_on_a = cf.on_a;
        return out;
    }

    // Elastic energy stored in the bond: Fn^2/(2 Kn) + Fs^2/(2 Ks) (+ Mb^2/(2 Kr) + Mt^2/(2 Ktw)), given Fn
    // and the bond's normal n.
    static double elastic_energy(const Constants& c, const State& s, double fn, const Vec3& n) {
        if (s.status == BondStatus::Separated) return 0;
        double e = 0.5 * fn * fn / c.kn;
        if (c.ks > 0) e += 0.5 * norm2(s.shear_force) / c.ks;
        if constexpr (Moments) {
            const double twist = twist_of(s.moment, n);
            if (c.kr > 0) e += 0.5 * norm2(bending_of(s.moment, n, twist)) / c.kr;
            if (c.ktw > 0) e += 0.5 * twist * twist / c.ktw;
        } else {
            (void)n;
        }
        return e;
    }

    // The twisting moment [N m]: the bond moment's component along n. The bending moment is the rest.
    static double twist_of(const Vec3& moment, const Vec3& n) { return dot(n, moment); }
    static Vec3 bending_of(const Vec3& moment, const Vec3& n, double twist) { return moment - n * twist; }

  private:
    // Incremental bending and twisting moments (eqs. 7-8; YADE useIncrementalForm), carried as their sum:
    // YADE turns each with the tangent plane, a linear map, so their sum turns the same; each part is then
    // read off the current n, which keeps the twist along n and the bending across it (YADE's two vectors
    // drift off those directions at second order in the step's rotation).
    template <bool Rotations>
    static void update_moments(const Constants& c, State& s, const PairKinematics& k, const PairFrame& f,
                               double dt) {
        if constexpr (!Rotations) {
            (void)k;
            (void)dt;
            return;
        } else {
            const Vec3 rel_w = k.wb - k.wa;
            const Vec3 w_twist = f.n * dot(f.n, rel_w);
            const Vec3 w_bend = rel_w - w_twist;
            rotate_into_current_plane<true>(s.moment, f);
            s.moment -= w_bend * (c.kr * dt) + w_twist * (c.ktw * dt);
        }
    }
};

}  // namespace gmdem
