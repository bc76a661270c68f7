// AVX-512 kernels of the slot layout (bond_kernel.hpp, slot_layout.hpp), selected at run time: the default
// build targets x86-64-v2, so only these functions carry the AVX-512 target and they run only where
// simd_kernels_supported() says the CPU has it.
//
// They repeat the scalar code's operations in the same order on 8 bonds or spheres at a time, with no fused
// multiply-add (this file is compiled with -ffp-contract=off, engine/CMakeLists.txt), so every lane gives the
// scalar result bit for bit: IEEE add, multiply, divide and square root are correctly rounded in both.
// Bonds that are not intact-and-holding this step (breaking now, broken and touching) go to the law's
// scalar compute, lane by lane; broken bonds whose spheres are apart are handled in the vector path.
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_pd() (a self-initialised variable), which its
// -Wuninitialized reports once inlined (a known false positive); nothing in this file reads an undefined
// lane.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "engine/core/bond_kernel.hpp"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_law_elastoplastic.hpp"
#include "engine/core/power_function.hpp"
#include "engine/core/reference_kernel.hpp"
#include "engine/core/slot_layout.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GMDEM_AVX512_KERNELS 1
#include <immintrin.h>
#define GMDEM_AVX512 \
    __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw,avx2,avx,popcnt,bmi,bmi2,prfchw")))
#endif

namespace gmdem {

#if GMDEM_AVX512_KERNELS

bool simd_kernels_supported() {
    static const bool ok = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
               __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
    }();
    return ok;
}

namespace simd {
namespace {

using Brittle = CohesiveBrittleLaw<false>;
using BrittleConstants = Brittle::Constants;
using BrittleMoments = CohesiveBrittleLaw<true>;
using MomentConstants = BrittleMoments::Constants;
using PlasticConstants = ElastoplasticLaw::Constants;
static_assert(sizeof(BrittleConstants) % sizeof(double) == 0 &&
                  sizeof(PlasticConstants) % sizeof(double) == 0,
              "Constants must be arrays of doubles");
static_assert(std::is_standard_layout_v<BrittleConstants> && std::is_standard_layout_v<PlasticConstants>,
              "the AVX-512 kernel reads the Constants' fields by offsetof");
constexpr std::size_t kAhead = 8;  // software prefetch distance of the bond sweep [chunks]
constexpr int kSlotGroup = 2;      // slots the bond sweep interleaves (bond_sweep)

// Indices of 8 lanes into a particle (or slot) array: a unit-stride run when the lattice gives one.
struct Lanes {
    __m256i idx;
    __mmask8 valid;
    bool contiguous;
    std::int64_t base;
};

GMDEM_AVX512 inline Lanes lanes_of(__m256i idx, __mmask8 valid, std::size_t limit) {
    Lanes l;
    l.idx = idx;
    l.valid = valid;
    l.contiguous = false;
    l.base = 0;
    if (l.valid) {
        const int first = std::countr_zero(static_cast<unsigned>(l.valid));
        const std::uint32_t at_first = static_cast<std::uint32_t>(
            _mm256_cvtsi256_si32(_mm256_permutexvar_epi32(_mm256_set1_epi32(first), idx)));
        const std::int64_t base = static_cast<std::int64_t>(at_first) - first;
        const __m256i expect = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(base)),
                                                _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
        l.contiguous = base >= 0 && static_cast<std::size_t>(base) + 8 <= limit &&
                       _mm256_mask_cmpeq_epi32_mask(l.valid, idx, expect) == l.valid;
        l.base = base;
    }
    return l;
}

// Lanes with a bond (index not kNone) among `select`.
GMDEM_AVX512 inline Lanes lanes_at(const std::uint32_t* p, std::size_t limit, __mmask8 select) {
    const __m256i idx = _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
    const __mmask8 valid =
        static_cast<__mmask8>(_mm256_cmpneq_epu32_mask(idx, _mm256_set1_epi32(-1)) & select);
    return lanes_of(idx, valid, limit);
}

// Values of arr at the lanes' indices (0 in invalid lanes).
GMDEM_AVX512 inline __m512d load_lanes(const double* arr, const Lanes& l) {
    if (l.contiguous) return _mm512_maskz_loadu_pd(l.valid, arr + l.base);
    return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), l.valid, l.idx, arr, 8);
}

GMDEM_AVX512 inline __mmask8 tail_mask(std::size_t i0, std::size_t n) {
    return i0 + 8 <= n ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << (n - i0)) - 1u);
}

struct Vec8 {
    __m512d x, y, z;
};

GMDEM_AVX512 inline __m512d dot8(const Vec8& a, const Vec8& b) {
    return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(a.x, b.x), _mm512_mul_pd(a.y, b.y)),
                         _mm512_mul_pd(a.z, b.z));
}

// cross(a, b) = {a.y b.z - a.z b.y, a.z b.x - a.x b.z, a.x b.y - a.y b.x} (vec3.hpp)
GMDEM_AVX512 inline Vec8 cross8(const Vec8& a, const Vec8& b) {
    return {_mm512_sub_pd(_mm512_mul_pd(a.y, b.z), _mm512_mul_pd(a.z, b.y)),
            _mm512_sub_pd(_mm512_mul_pd(a.z, b.x), _mm512_mul_pd(a.x, b.z)),
            _mm512_sub_pd(_mm512_mul_pd(a.x, b.y), _mm512_mul_pd(a.y, b.x))};
}

// rotate_into_current_plane's step (contact_kinematics.hpp): v -= cross(v, axis).
GMDEM_AVX512 inline void rotate8(Vec8& v, const Vec8& axis) {
    const Vec8 r = cross8(v, axis);
    v = {_mm512_sub_pd(v.x, r.x), _mm512_sub_pd(v.y, r.y), _mm512_sub_pd(v.z, r.z)};
}

// YADE cundallDamping2nd as integrate_sphere (leapfrog_integrator.hpp): a (1 - lambda sign(a (v + (0.5 dt)
// a))). lambda sign is exact (lambda, -lambda or 0), so the factor is one of three numbers made once
// (Damping8): 1 - lambda, 1 + lambda, or 1 where the sign is 0 or NaN.
struct Damping8 {
    __m512d half_dt, pulled, pushed;  // 0.5 dt; 1 - lambda (sign +1); 1 - (-lambda) (sign -1)
};
GMDEM_AVX512 inline Damping8 damping8(double dt, double lambda) {
    const __m512d one = _mm512_set1_pd(1.0), l = _mm512_set1_pd(lambda);
    return {_mm512_set1_pd(0.5 * dt), _mm512_sub_pd(one, _mm512_mul_pd(l, one)),
            _mm512_sub_pd(one, _mm512_mul_pd(l, _mm512_set1_pd(-1.0)))};
}
GMDEM_AVX512 inline __m512d damp8(__m512d acc, __m512d v, const Damping8& d) {
    const __m512d zero = _mm512_setzero_pd();
    const __m512d s = _mm512_mul_pd(acc, _mm512_add_pd(v, _mm512_mul_pd(d.half_dt, acc)));
    __m512d factor =
        _mm512_mask_mov_pd(_mm512_set1_pd(1.0), _mm512_cmp_pd_mask(s, zero, _CMP_GT_OQ), d.pulled);
    factor = _mm512_mask_mov_pd(factor, _mm512_cmp_pd_mask(s, zero, _CMP_LT_OQ), d.pushed);
    return _mm512_mul_pd(acc, factor);
}

template <class T>
GMDEM_AVX512 inline void prefetch(const T* p) {
    _mm_prefetch(reinterpret_cast<const char*>(p), _MM_HINT_T0);
}

// Stores 3 components of 8 lanes at base[dst_l], base[dst_l + 8], base[dst_l + 16]: as at most two
// unit-stride runs (a run of consecutive spheres crosses at most one chunk boundary), else scattered. With
// base2, a second 3-vector (vx2, vy2, vz2) goes to the same places of base2 (forces and torques).
GMDEM_AVX512 inline void store_vec3_lanes(double* base, __m256i dst, __mmask8 lanes, __m512d vx, __m512d vy,
                                          __m512d vz, double* base2 = nullptr,
                                          __m512d vx2 = _mm512_setzero_pd(),
                                          __m512d vy2 = _mm512_setzero_pd(),
                                          __m512d vz2 = _mm512_setzero_pd()) {
    const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    for (int piece = 0; piece < 2 && lanes; ++piece) {
        const int first = std::countr_zero(static_cast<unsigned>(lanes));
        const std::int64_t d0 = static_cast<std::int64_t>(static_cast<std::uint32_t>(_mm256_cvtsi256_si32(
                                    _mm256_permutexvar_epi32(_mm256_set1_epi32(first), dst)))) -
                                first;
        if (d0 < 0) break;
        const __mmask8 run = _mm256_mask_cmpeq_epi32_mask(
            lanes, dst, _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(d0)), iota));
        double* p = base + d0;
        _mm512_mask_storeu_pd(p, run, vx);
        _mm512_mask_storeu_pd(p + 8, run, vy);
        _mm512_mask_storeu_pd(p + 16, run, vz);
        if (base2) {
            double* p2 = base2 + d0;
            _mm512_mask_storeu_pd(p2, run, vx2);
            _mm512_mask_storeu_pd(p2 + 8, run, vy2);
            _mm512_mask_storeu_pd(p2 + 16, run, vz2);
        }
        lanes = static_cast<__mmask8>(lanes & ~run);
    }
    if (lanes) {
        const __m256i dy = _mm256_add_epi32(dst, _mm256_set1_epi32(8)),
                      dz = _mm256_add_epi32(dst, _mm256_set1_epi32(16));
        _mm512_mask_i32scatter_pd(base, lanes, dst, vx, 8);
        _mm512_mask_i32scatter_pd(base, lanes, dy, vy, 8);
        _mm512_mask_i32scatter_pd(base, lanes, dz, vz, 8);
        if (base2) {
            _mm512_mask_i32scatter_pd(base2, lanes, dst, vx2, 8);
            _mm512_mask_i32scatter_pd(base2, lanes, dy, vy2, 8);
            _mm512_mask_i32scatter_pd(base2, lanes, dz, vz2, 8);
        }
    }
}

// The law-specific parts of the bond sweep: which law, its constants' layout, its per-slot state.
struct BrittleSweep {
    using Law = Brittle;
    using Constants = BrittleConstants;
    static constexpr bool kPlastic = false, kMoments = false;
};
struct PlasticSweep {
    using Law = ElastoplasticLaw;
    using Constants = PlasticConstants;
    static constexpr bool kPlastic = true, kMoments = false;
};
struct MomentSweep {  // the brittle law with bending and twisting moments (rotations free)
    using Law = BrittleMoments;
    using Constants = MomentConstants;
    static constexpr bool kPlastic = false, kMoments = true;
};
static_assert(sizeof(MomentConstants) == sizeof(BrittleConstants) &&
                  std::is_standard_layout_v<MomentConstants>,
              "the moment law's constants are the brittle law's");

// One lane by the law's own scalar code (what the scalar kernel does for every bond).
template <class K, bool Rot>
GMDEM_AVX512 void scalar_lane(const SlotBondArgs& a, std::size_t slot, std::uint32_t ia, std::uint32_t ib,
                              const typename K::Constants& c, double* own, double* own_t,
                              BondSweepStats& out) {
    PairKinematics kin;
    kin.d = {a.x[ib] - a.x[ia], a.y[ib] - a.y[ia], a.z[ib] - a.z[ia]};
    kin.dv = {a.vx[ib] - a.vx[ia], a.vy[ib] - a.vy[ia], a.vz[ib] - a.vz[ia]};
    kin.ra = a.radius[ia];
    kin.rb = a.radius[ib];
    kin.avoid_granular_ratcheting = a.avoid_granular_ratcheting;
    if constexpr (Rot) {
        kin.wa = {a.wx[ia], a.wy[ia], a.wz[ia]};
        kin.wb = {a.wx[ib], a.wy[ib], a.wz[ib]};
    }
    const std::size_t v = SlotLayout::vec3_of_slot(slot), w = a.back_entry[slot];
    typename K::Law::State s;
    s.shear_force = {a.shear[v], a.shear[v + 8], a.shear[v + 16]};
    s.status = static_cast<BondStatus>(a.status[slot]);
    if constexpr (K::kPlastic) s.plastic_elongation_m = a.plastic[slot];
    if constexpr (K::kMoments) s.moment = {a.moment[v], a.moment[v + 8], a.moment[v + 16]};
    const auto o = K::Law::template compute<Rot>(c, s, kin, a.dt);
    a.shear[v] = s.shear_force.x;
    a.shear[v + 8] = s.shear_force.y;
    a.shear[v + 16] = s.shear_force.z;
    a.status[slot] = static_cast<std::uint8_t>(s.status);
    if constexpr (K::kPlastic) a.plastic[slot] = s.plastic_elongation_m;
    if constexpr (K::kMoments) {
        a.moment[v] = s.moment.x;
        a.moment[v + 8] = s.moment.y;
        a.moment[v + 16] = s.moment.z;
    }
    own[0] = o.force_on_a.x;
    own[8] = o.force_on_a.y;
    own[16] = o.force_on_a.z;
    a.f_back[w] = -o.force_on_a.x;
    a.f_back[w + 8] = -o.force_on_a.y;
    a.f_back[w + 16] = -o.force_on_a.z;
    if constexpr (Rot) {
        const Vec3 ta = bond_torque_on_a(kin, o), tb = bond_torque_on_b(kin, o);
        own_t[0] = ta.x;
        own_t[8] = ta.y;
        own_t[16] = ta.z;
        a.t_back[w] = tb.x;
        a.t_back[w + 8] = tb.y;
        a.t_back[w + 16] = tb.z;
    }
    out.broke += o.broke_now ? 1 : 0;
    out.utilization_sq = std::max(out.utilization_sq, o.utilization_sq);
}

// A law's constants on 8 lanes (bond_law_*.hpp): the brittle law's, and the elastoplastic backbone's (yield
// force and elongation, exponent, hardening slope, plastic elongations at yield and at break, yield drop
// slope and span, hardening onset).
struct Constants8 {
    __m512d kn, ks, fn_max, fs_max, tan_phi, fy, uy, expo, kh, up_yield, up_break, kd, drop, harden;
};

// The constants at c, every lane the same (uniform) or lane l's at c[l] (one record per slot, gathered).
template <class K>
GMDEM_AVX512 inline Constants8 constants8(const typename K::Constants* c, bool uniform) {
    using C = typename K::Constants;
    const double* base = reinterpret_cast<const double*>(c);
    const __m512i stride = _mm512_mullo_epi64(_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7),
                                              _mm512_set1_epi64(static_cast<long long>(sizeof(C) / 8)));
    auto field = [&](std::size_t offset) GMDEM_AVX512 {
        return uniform ? _mm512_set1_pd(base[offset / 8]) : _mm512_i64gather_pd(stride, base + offset / 8, 8);
    };
    Constants8 r{};
    r.kn = field(offsetof(C, kn));
    r.ks = field(offsetof(C, ks));
    r.fn_max = field(offsetof(C, fn_max));
    r.fs_max = field(offsetof(C, fs_max));
    r.tan_phi = field(offsetof(C, tan_phi));
    if constexpr (K::kPlastic) {
        r.fy = field(offsetof(C, fy));
        r.uy = field(offsetof(C, uy_m));
        r.expo = field(offsetof(C, exponent));
        r.kh = field(offsetof(C, kh));
        r.up_yield = field(offsetof(C, up_yield_m));
        r.up_break = field(offsetof(C, up_break_m));
        r.kd = field(offsetof(C, kd));
        r.drop = field(offsetof(C, drop_m));
        r.harden = field(offsetof(C, harden_m));
    }
    return r;
}

// The moment law's stiffnesses times dt and squared strengths on 8 lanes, as constants8: the same products
// as the scalar law forms (CohesiveBrittleLaw::compute), made once per sweep when the constants are uniform.
// rolling, twisting: the lanes whose strength is checked (> 0); calm_sq: a quarter of the smaller checked
// strength's square (+inf where neither is).
struct Moments8 {
    __m512d kr_dt, ktw_dt, mr_sq, mt_sq, calm_sq;
    __mmask8 rolling, twisting;
};
GMDEM_AVX512 inline Moments8 moments8(const MomentConstants* c, bool uniform, __m512d dt) {
    using C = MomentConstants;
    const double* base = reinterpret_cast<const double*>(c);
    const __m512i stride = _mm512_mullo_epi64(_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7),
                                              _mm512_set1_epi64(static_cast<long long>(sizeof(C) / 8)));
    auto field = [&](std::size_t offset) GMDEM_AVX512 {
        return uniform ? _mm512_set1_pd(base[offset / 8]) : _mm512_i64gather_pd(stride, base + offset / 8, 8);
    };
    const __m512d mr = field(offsetof(C, mr_max)), mt = field(offsetof(C, mt_max)),
                  zero = _mm512_setzero_pd();
    Moments8 m;
    m.kr_dt = _mm512_mul_pd(field(offsetof(C, kr)), dt);
    m.ktw_dt = _mm512_mul_pd(field(offsetof(C, ktw)), dt);
    m.mr_sq = _mm512_mul_pd(mr, mr);
    m.mt_sq = _mm512_mul_pd(mt, mt);
    m.rolling = _mm512_cmp_pd_mask(mr, zero, _CMP_GT_OQ);
    m.twisting = _mm512_cmp_pd_mask(mt, zero, _CMP_GT_OQ);
    const __m512d quarter = _mm512_set1_pd(0.25);
    __m512d calm = _mm512_set1_pd(std::numeric_limits<double>::infinity());
    calm = _mm512_mask_mul_pd(calm, m.rolling, m.mr_sq, quarter);
    calm = _mm512_mask_min_pd(calm, m.twisting, calm, _mm512_mul_pd(m.mt_sq, quarter));
    // Below 2^-900 the rounding argument of the sweep's bound no longer holds (subnormals): check every lane.
    m.calm_sq =
        _mm512_mask_mov_pd(calm, _mm512_cmp_pd_mask(calm, _mm512_set1_pd(0x1p-900), _CMP_LT_OQ), zero);
    return m;
}

// c0 + c1 t on 8 lanes.
GMDEM_AVX512 inline __m512d linear8(double c0, double c1, __m512d t) {
    return _mm512_add_pd(_mm512_set1_pd(c0), _mm512_mul_pd(_mm512_set1_pd(c1), t));
}

// power_detail::estrin on 8 lanes.
template <int N>
GMDEM_AVX512 inline __m512d estrin8(const double (&c)[N], __m512d t) {
    auto pair = [&](int j) GMDEM_AVX512 { return linear8(c[j], c[j + 1], t); };
    const __m512d t2 = _mm512_mul_pd(t, t), t4 = _mm512_mul_pd(t2, t2), t8 = _mm512_mul_pd(t4, t4);
    const __m512d b0 = pair(0), b1 = pair(2), b2 = pair(4), b3 = pair(6), b4 = pair(8), b5 = pair(10);
    __m512d b6 = _mm512_set1_pd(c[12]);
    if constexpr (N == 14) b6 = pair(12);
    const __m512d d0 = _mm512_add_pd(_mm512_add_pd(b0, _mm512_mul_pd(b1, t2)),
                                     _mm512_mul_pd(_mm512_add_pd(b2, _mm512_mul_pd(b3, t2)), t4));
    const __m512d d1 = _mm512_add_pd(_mm512_add_pd(b4, _mm512_mul_pd(b5, t2)), _mm512_mul_pd(b6, t4));
    return _mm512_add_pd(d0, _mm512_mul_pd(d1, t8));
}

// power_of_positive (power_function.hpp) on 8 lanes: the same operations in the same order. frexp is
// getmant/getexp, ldexp is scalef, rint is roundscale to nearest: all exact (or, into the subnormals, one
// rounding of the same exact product), so every lane is the scalar result bit for bit.
GMDEM_AVX512 inline __m512d power8(__m512d x, __m512d y) {
    using namespace power_detail;
    const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
    const __mmask8 positive = _mm512_cmp_pd_mask(x, zero, _CMP_GT_OQ);
    // log_of_positive
    __m512d m = _mm512_getmant_pd(x, _MM_MANT_NORM_p5_1, _MM_MANT_SIGN_src);  // [0.5, 1)
    __m512d k = _mm512_add_pd(_mm512_getexp_pd(x), one);                      // frexp's exponent
    const __mmask8 low = _mm512_cmp_pd_mask(m, _mm512_set1_pd(kSqrtHalf), _CMP_LT_OQ);
    m = _mm512_mask_mul_pd(m, low, m, _mm512_set1_pd(2.0));
    k = _mm512_mask_sub_pd(k, low, k, one);
    const __m512d s = _mm512_div_pd(_mm512_sub_pd(m, one), _mm512_add_pd(m, one));
    const __m512d ln_m = _mm512_mul_pd(_mm512_add_pd(s, s), estrin8(kAtanh, _mm512_mul_pd(s, s)));
    const __m512d ln_x = _mm512_add_pd(_mm512_mul_pd(k, _mm512_set1_pd(kLn2Hi)),
                                       _mm512_add_pd(_mm512_mul_pd(k, _mm512_set1_pd(kLn2Lo)), ln_m));
    // exp_of(y ln x)
    const __m512d v = _mm512_mul_pd(y, ln_x);
    const __mmask8 underflow = _mm512_cmp_pd_mask(v, _mm512_set1_pd(kExpUnderflow), _CMP_LT_OQ);
    const __m512d q = _mm512_roundscale_pd(_mm512_mul_pd(v, _mm512_set1_pd(kInvLn2)),
                                           _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    const __m512d r = _mm512_sub_pd(_mm512_sub_pd(v, _mm512_mul_pd(q, _mm512_set1_pd(kLn2Hi))),
                                    _mm512_mul_pd(q, _mm512_set1_pd(kLn2Lo)));
    const __m512d e = _mm512_scalef_pd(estrin8(kExp, r), q);
    return _mm512_maskz_mov_pd(static_cast<__mmask8>(positive & ~underflow), e);
}

// std::max(a, b) = a < b ? b : a, lane by lane.
GMDEM_AVX512 inline __m512d std_max8(__m512d a, __m512d b) {
    return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(a, b, _CMP_LT_OQ), a, b);
}

// The sweep of bond_kernel.hpp for one law (K: BrittleSweep or PlasticSweep). Each slot of 8 lanes: the pair
// frame (contact_kinematics.hpp, rotations blocked), the shear history (eq. 3), then the law's normal force,
// breakage and utilisation for the lanes whose bond is intact before and after the step; the others (breaking
// now, broken and touching) by the law's scalar compute, except broken pairs that are apart (no force).
//
// The slots go kSlotGroup at a time, every statement written once per slot in turn: one slot's arithmetic is
// a chain (partner load, |d|, sqrt, divide, normal, shear rotation, breakage, force) some 120 cycles long
// that fills the core's floating-point scheduler before the next slot's independent chain can start;
// interleaving two chains lets them overlap (three at a time spill registers). Each lane's operations are
// unchanged.
#define GMDEM_EACH _Pragma("GCC unroll 4") for (int g = 0; g < G; ++g)
template <class K, bool Uniform, bool Rot>
GMDEM_AVX512 void bond_sweep(const SlotBondArgs& a, const std::uint32_t* chunks, std::size_t count,
                             const std::uint8_t* lane_mask, bool want, double* own, double* own_t,
                             const std::uint32_t* own_entry, BondSweepStats& out) {
    using C = typename K::Constants;
    const auto* cst = static_cast<const C*>(a.constants);
    const __m512d dt = _mm512_set1_pd(a.dt), zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
    const __m512d half = _mm512_set1_pd(0.5), half_dt = _mm512_set1_pd(0.5 * a.dt);
    const __m512d sign_bit = _mm512_set1_pd(-0.0);
    const std::size_t n = a.n, S = a.owned_slots;
    const bool ratchet = a.avoid_granular_ratcheting;
    const double *px = a.x, *py = a.y, *pz = a.z, *pvx = a.vx, *pvy = a.vy, *pvz = a.vz, *prad = a.radius;
    double *shear = a.shear, *f_back = a.f_back, *t_back = a.t_back;
    // Brittle law, uniform constants with tan(phi) = 0 (the paper's case): the bounds of the utilisation
    // quotients are the same for every bond, and rounding is monotone, so max(a_k / c) = max(a_k) / c
    // exactly: track the numerators per lane and divide once at the end.
    const bool lazy_util = !K::kPlastic && Uniform && cst[0].tan_phi == 0;
    __m512d max_un_num = zero, max_us_num = zero, max_util = zero;
    Constants8 uniform_c8{};
    if constexpr (Uniform) uniform_c8 = constants8<K>(cst, true);
    Moments8 uniform_m8{};
    if constexpr (Uniform && K::kMoments) uniform_m8 = moments8(cst, true, dt);

    // Slots ci * S + r for the G pairs (ci[g], r[g]) of list entry and slot.
    auto slots = [&]<int G>(const std::size_t(&ci)[G], const std::size_t(&r)[G]) GMDEM_AVX512 {
        std::size_t i0[G], slot0[G], v0[G];
        __mmask8 live[G], own_lanes[G];
        Lanes b[G];
        double *own_r[G], *own_t_r[G];
        unsigned any_valid = 0;
        GMDEM_EACH {
            const std::size_t c = chunks[ci[g]];
            i0[g] = c * 8;
            live[g] = tail_mask(i0[g], n);
            slot0[g] = (c * S + r[g]) * 8;
            v0[g] = slot0[g] * 3;
            const __mmask8 select = lane_mask == nullptr
                                        ? static_cast<__mmask8>(0xFF)
                                        : static_cast<__mmask8>(want ? lane_mask[ci[g] * S + r[g]]
                                                                     : ~lane_mask[ci[g] * S + r[g]]);
            b[g] = lanes_at(a.partner + slot0[g], n, select);
            any_valid |= b[g].valid;
            // A list with own_entry (cross bonds) shares its owner entries with other threads: it writes only
            // its lanes. Otherwise the entries are the list's own and every lane is written (0 without a
            // bond).
            own_r[g] = own + ((own_entry ? own_entry[ci[g]] : ci[g]) * S + r[g]) * 24;
            if constexpr (Rot) own_t_r[g] = own_t + ((own_entry ? own_entry[ci[g]] : ci[g]) * S + r[g]) * 24;
            own_lanes[g] = own_entry ? b[g].valid : static_cast<__mmask8>(0xFF);
            if (ci[g] + kAhead <
                count) {  // the partner data and force entries of the same slot kAhead chunks on
                const std::size_t ahead = (static_cast<std::size_t>(chunks[ci[g] + kAhead]) * S + r[g]) * 8;
                const std::uint32_t pb = a.partner[ahead];
                if (pb != SlotLayout::kNone) {
                    for (const double* arr : {px, py, pz, pvx, pvy, pvz}) {
                        _mm_prefetch(reinterpret_cast<const char*>(arr + pb), _MM_HINT_T0);
                        _mm_prefetch(reinterpret_cast<const char*>(arr + pb + 7), _MM_HINT_T0);
                    }
                    const double* fb = f_back + a.back_entry[ahead];
                    for (int k : {0, 8, 16, 23})
                        _mm_prefetch(reinterpret_cast<const char*>(fb + k), _MM_HINT_ET0);  // prefetchw
                }
            }
        }
        if (!any_valid) {
            GMDEM_EACH {
                _mm512_mask_store_pd(own_r[g], own_lanes[g], zero);
                _mm512_mask_store_pd(own_r[g] + 8, own_lanes[g], zero);
                _mm512_mask_store_pd(own_r[g] + 16, own_lanes[g], zero);
                if constexpr (Rot) {
                    _mm512_mask_store_pd(own_t_r[g], own_lanes[g], zero);
                    _mm512_mask_store_pd(own_t_r[g] + 8, own_lanes[g], zero);
                    _mm512_mask_store_pd(own_t_r[g] + 16, own_lanes[g], zero);
                }
            }
            return;
        }
        // A slot without bonds in the group runs the arithmetic on +0 partner data with every lane masked
        // off: it stores 0 forces where the single-slot path stores them, and nothing else.
        Constants8 slot_c8[Uniform ? 1 : G];
        if constexpr (!Uniform) GMDEM_EACH slot_c8[g] = constants8<K>(cst + slot0[g], false);
        Moments8 slot_m8[Uniform || !K::kMoments ? 1 : G];
        if constexpr (!Uniform && K::kMoments) GMDEM_EACH slot_m8[g] = moments8(cst + slot0[g], false, dt);
        auto m8 = [&](int g) GMDEM_AVX512 -> const Moments8& {
            if constexpr (Uniform || !K::kMoments)
                return uniform_m8;
            else
                return slot_m8[g];
        };
        auto c8 = [&](int g) GMDEM_AVX512 -> const Constants8& {
            if constexpr (Uniform)
                return uniform_c8;
            else
                return slot_c8[g];
        };
        // pair_frame (contact_kinematics.hpp). The owner's data is reloaded per slot (L1).
        Vec8 d[G], dv[G];
        GMDEM_EACH {
            d[g] = {_mm512_sub_pd(load_lanes(px, b[g]), _mm512_maskz_loadu_pd(live[g], px + i0[g])),
                    _mm512_sub_pd(load_lanes(py, b[g]), _mm512_maskz_loadu_pd(live[g], py + i0[g])),
                    _mm512_sub_pd(load_lanes(pz, b[g]), _mm512_maskz_loadu_pd(live[g], pz + i0[g]))};
        }
        GMDEM_EACH {
            dv[g] = {_mm512_sub_pd(load_lanes(pvx, b[g]), _mm512_maskz_loadu_pd(live[g], pvx + i0[g])),
                     _mm512_sub_pd(load_lanes(pvy, b[g]), _mm512_maskz_loadu_pd(live[g], pvy + i0[g])),
                     _mm512_sub_pd(load_lanes(pvz, b[g]), _mm512_maskz_loadu_pd(live[g], pvz + i0[g]))};
        }
        // ra + rb: one constant when every sphere has the same radius (r + r, the same number).
        __m512d rsum[G], dist[G], inv[G], un[G];
        GMDEM_EACH {
            rsum[g] = a.uniform_radius ? _mm512_set1_pd(prad[0] + prad[0])
                                       : _mm512_add_pd(_mm512_maskz_loadu_pd(live[g], prad + i0[g]),
                                                       load_lanes(prad, b[g]));
        }
        // With rotations: each sphere's radius.
        __m512d ra[Rot ? G : 1], rb[Rot ? G : 1];
        if constexpr (Rot) {
            GMDEM_EACH {
                if (a.uniform_radius) {
                    ra[g] = rb[g] = _mm512_set1_pd(prad[0]);
                } else {
                    ra[g] = _mm512_maskz_loadu_pd(live[g], prad + i0[g]);
                    rb[g] = load_lanes(prad, b[g]);
                }
            }
        }
        GMDEM_EACH dist[g] = _mm512_sqrt_pd(dot8(d[g], d[g]));
        GMDEM_EACH inv[g] = _mm512_div_pd(one, dist[g]);
        Vec8 n8[G], dp[G], np[G], rv[G], dus[G];
        GMDEM_EACH n8[g] = {_mm512_mul_pd(d[g].x, inv[g]), _mm512_mul_pd(d[g].y, inv[g]),
                            _mm512_mul_pd(d[g].z, inv[g])};
        GMDEM_EACH un[g] = _mm512_sub_pd(rsum[g], dist[g]);
        GMDEM_EACH {
            dp[g] = {_mm512_sub_pd(d[g].x, _mm512_mul_pd(dv[g].x, dt)),
                     _mm512_sub_pd(d[g].y, _mm512_mul_pd(dv[g].y, dt)),
                     _mm512_sub_pd(d[g].z, _mm512_mul_pd(dv[g].z, dt))};
        }
        GMDEM_EACH {
            const __m512d invp = _mm512_div_pd(one, _mm512_sqrt_pd(dot8(dp[g], dp[g])));
            np[g] = {_mm512_mul_pd(dp[g].x, invp), _mm512_mul_pd(dp[g].y, invp),
                     _mm512_mul_pd(dp[g].z, invp)};
        }
        // ScGeom::getIncidentVel: the translational relative velocity times alpha = (rA + rB) / |d|.
        GMDEM_EACH {
            const __m512d alpha = ratchet ? _mm512_mul_pd(rsum[g], inv[g]) : one;
            rv[g] = {_mm512_mul_pd(dv[g].x, alpha), _mm512_mul_pd(dv[g].y, alpha),
                     _mm512_mul_pd(dv[g].z, alpha)};
        }
        // With rotations, the spheres' spin at their lever arms: rA, rB along +-n (avoidGranularRatcheting),
        // else the contact point's (r - un/2); then the spin of the tangent plane about n, and with moments
        // the relative spin. The spins are loaded here and used up at once: x86 GCC keeps the source order,
        // and spins kept live across the frame would spill.
        Vec8 twist[Rot ? G : 1], rel_w[K::kMoments ? G : 1];
        if constexpr (Rot) {
            Vec8 wa[G], wb[G];
            GMDEM_EACH {
                wa[g] = {_mm512_maskz_loadu_pd(live[g], a.wx + i0[g]),
                         _mm512_maskz_loadu_pd(live[g], a.wy + i0[g]),
                         _mm512_maskz_loadu_pd(live[g], a.wz + i0[g])};
                wb[g] = {load_lanes(a.wx, b[g]), load_lanes(a.wy, b[g]), load_lanes(a.wz, b[g])};
            }
            GMDEM_EACH {
                const __m512d lever_a = ratchet ? ra[g] : _mm512_sub_pd(ra[g], _mm512_mul_pd(half, un[g]));
                const __m512d lever_b = ratchet ? rb[g] : _mm512_sub_pd(rb[g], _mm512_mul_pd(half, un[g]));
                const Vec8 arm_a = {_mm512_mul_pd(n8[g].x, lever_a), _mm512_mul_pd(n8[g].y, lever_a),
                                    _mm512_mul_pd(n8[g].z, lever_a)};
                // n (-lever_b); with equal spheres exactly -arm_a (a product's rounding is symmetric in
                // sign).
                Vec8 arm_b = {_mm512_xor_pd(arm_a.x, sign_bit), _mm512_xor_pd(arm_a.y, sign_bit),
                              _mm512_xor_pd(arm_a.z, sign_bit)};
                if (!a.uniform_radius) {
                    const __m512d neg_b = _mm512_xor_pd(lever_b, sign_bit);
                    arm_b = {_mm512_mul_pd(n8[g].x, neg_b), _mm512_mul_pd(n8[g].y, neg_b),
                             _mm512_mul_pd(n8[g].z, neg_b)};
                }
                const Vec8 spin_b = cross8(wb[g], arm_b), spin_a = cross8(wa[g], arm_a);
                rv[g] = {_mm512_sub_pd(_mm512_add_pd(rv[g].x, spin_b.x), spin_a.x),
                         _mm512_sub_pd(_mm512_add_pd(rv[g].y, spin_b.y), spin_a.y),
                         _mm512_sub_pd(_mm512_add_pd(rv[g].z, spin_b.z), spin_a.z)};
            }
            GMDEM_EACH {
                const Vec8 wsum = {_mm512_add_pd(wa[g].x, wb[g].x), _mm512_add_pd(wa[g].y, wb[g].y),
                                   _mm512_add_pd(wa[g].z, wb[g].z)};
                const __m512d spin = _mm512_mul_pd(half_dt, dot8(n8[g], wsum));
                twist[g] = {_mm512_mul_pd(n8[g].x, spin), _mm512_mul_pd(n8[g].y, spin),
                            _mm512_mul_pd(n8[g].z, spin)};
            }
            if constexpr (K::kMoments)
                GMDEM_EACH rel_w[g] = {_mm512_sub_pd(wb[g].x, wa[g].x), _mm512_sub_pd(wb[g].y, wa[g].y),
                                       _mm512_sub_pd(wb[g].z, wa[g].z)};
        }
        // The bond moment (eqs. 7-8, CohesiveBrittleLaw::update_moments): carried into the current plane as
        // the shear force, then minus the relative spin's bending and twisting parts times Kr dt, Ktw dt. It
        // is done here, where the relative spin is made, so that only the moment stays live to the torques.
        Vec8 tilt[G];  // rotate_into_current_plane's n_prev x n
        GMDEM_EACH tilt[g] = cross8(np[g], n8[g]);
        Vec8 mom[K::kMoments ? G : 1];
        __mmask8 moment_breaks[K::kMoments ? G : 1];
        if constexpr (K::kMoments) {
            static_assert(Rot, "moments need rotations");
            GMDEM_EACH {
                const std::size_t v = v0[g];
                mom[g] = {_mm512_load_pd(a.moment + v), _mm512_load_pd(a.moment + v + 8),
                          _mm512_load_pd(a.moment + v + 16)};
                rotate8(mom[g], tilt[g]);
                rotate8(mom[g], twist[g]);
                const __m512d along = dot8(n8[g], rel_w[g]);
                const Vec8 w_twist = {_mm512_mul_pd(n8[g].x, along), _mm512_mul_pd(n8[g].y, along),
                                      _mm512_mul_pd(n8[g].z, along)};
                const Vec8 w_bend = {_mm512_sub_pd(rel_w[g].x, w_twist.x),
                                     _mm512_sub_pd(rel_w[g].y, w_twist.y),
                                     _mm512_sub_pd(rel_w[g].z, w_twist.z)};
                const Moments8& k = m8(g);
                mom[g] = {_mm512_sub_pd(mom[g].x, _mm512_add_pd(_mm512_mul_pd(w_bend.x, k.kr_dt),
                                                                _mm512_mul_pd(w_twist.x, k.ktw_dt))),
                          _mm512_sub_pd(mom[g].y, _mm512_add_pd(_mm512_mul_pd(w_bend.y, k.kr_dt),
                                                                _mm512_mul_pd(w_twist.y, k.ktw_dt))),
                          _mm512_sub_pd(mom[g].z, _mm512_add_pd(_mm512_mul_pd(w_bend.z, k.kr_dt),
                                                                _mm512_mul_pd(w_twist.z, k.ktw_dt)))};
            }
            // Its bending part (across n) or its twisting part (along n) past its strength breaks the bond.
            // Each part's square is at most |M|^2 (1 + 1e-14), so lanes with |M|^2 at most a quarter of the
            // smaller strength's square cannot break: the parts are computed only where a lane can.
            GMDEM_EACH {
                const Moments8& k = m8(g);
                const __mmask8 near = static_cast<__mmask8>(
                    b[g].valid & ~_mm512_cmp_pd_mask(dot8(mom[g], mom[g]), k.calm_sq, _CMP_LE_OQ));
                moment_breaks[g] = 0;
                if (near) {
                    const __m512d tw = dot8(n8[g], mom[g]);  // twist_of, bending_of
                    const Vec8 bend = {_mm512_sub_pd(mom[g].x, _mm512_mul_pd(n8[g].x, tw)),
                                       _mm512_sub_pd(mom[g].y, _mm512_mul_pd(n8[g].y, tw)),
                                       _mm512_sub_pd(mom[g].z, _mm512_mul_pd(n8[g].z, tw))};
                    const __mmask8 rolling =
                        k.rolling & _mm512_cmp_pd_mask(dot8(bend, bend), k.mr_sq, _CMP_GT_OQ);
                    const __mmask8 twisting =
                        k.twisting & _mm512_cmp_pd_mask(_mm512_mul_pd(tw, tw), k.mt_sq, _CMP_GT_OQ);
                    moment_breaks[g] = static_cast<__mmask8>(rolling | twisting);
                }
            }
        }
        // Shear history: rotate into the current plane (the increment is added below), while the
        // plane's turn is at hand.
        Vec8 s[G];
        __m512d fs2[G];
        GMDEM_EACH s[g] = {_mm512_load_pd(shear + v0[g]), _mm512_load_pd(shear + v0[g] + 8),
                           _mm512_load_pd(shear + v0[g] + 16)};
        GMDEM_EACH rotate8(s[g], tilt[g]);
        if constexpr (Rot) GMDEM_EACH rotate8(s[g], twist[g]);
        GMDEM_EACH {
            const __m512d ndv = dot8(n8[g], rv[g]);
            dus[g] = {_mm512_mul_pd(_mm512_sub_pd(rv[g].x, _mm512_mul_pd(n8[g].x, ndv)), dt),
                      _mm512_mul_pd(_mm512_sub_pd(rv[g].y, _mm512_mul_pd(n8[g].y, ndv)), dt),
                      _mm512_mul_pd(_mm512_sub_pd(rv[g].z, _mm512_mul_pd(n8[g].z, ndv)), dt)};
        }
        // Status: Bonded = 0, Separated = 2.
        __mmask8 bonded[G], separated[G];
        GMDEM_EACH {
            const __m128i st = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a.status + slot0[g]));
            bonded[g] = static_cast<__mmask8>(_mm_cmpeq_epi8_mask(st, _mm_setzero_si128()) & b[g].valid);
            separated[g] = static_cast<__mmask8>(
                _mm_cmpeq_epi8_mask(st, _mm_set1_epi8(static_cast<char>(BondStatus::Separated))) &
                b[g].valid);
        }
        // Shear history: add the increment (eq. 3).
        GMDEM_EACH {
            const __m512d ks = c8(g).ks;
            s[g] = {_mm512_sub_pd(s[g].x, _mm512_mul_pd(dus[g].x, ks)),
                    _mm512_sub_pd(s[g].y, _mm512_mul_pd(dus[g].y, ks)),
                    _mm512_sub_pd(s[g].z, _mm512_mul_pd(dus[g].z, ks))};
        }
        GMDEM_EACH fs2[g] = dot8(s[g], s[g]);
        __m512d fn[G];      // normal force, > 0 in compression
        __mmask8 holds[G];  // intact before and after this step
        __m512d up_new[G];
        if constexpr (!K::kPlastic) {
            __m512d max_fs[G];
            GMDEM_EACH {
                const auto& [kn, ks, fn_max, fs_max, tan_phi, fy, uy, expo, kh, up_yield, up_break, kd, drop,
                             harden] = c8(g);
                fn[g] = _mm512_mul_pd(kn, un[g]);  // eq. 2
                // Breakage (eqs. 10-11): -fn > Cn A, or |Fs|^2 > max(0, Cs A + fn tan phi)^2.
                max_fs[g] = _mm512_add_pd(fs_max, _mm512_mul_pd(fn[g], tan_phi));
                const __m512d max_fs0 =
                    _mm512_max_pd(max_fs[g], zero);  // std::max(0.0, x): x if x > 0, else 0
                __mmask8 breaks = _mm512_cmp_pd_mask(_mm512_xor_pd(fn[g], sign_bit), fn_max, _CMP_GT_OQ) |
                                  _mm512_cmp_pd_mask(fs2[g], _mm512_mul_pd(max_fs0, max_fs0), _CMP_GT_OQ);
                if constexpr (K::kMoments) breaks = static_cast<__mmask8>(breaks | moment_breaks[g]);
                holds[g] = static_cast<__mmask8>(bonded[g] & ~breaks);
            }
            // Utilisation of intact bonds: max((fn < 0 && Cn A > 0) ? fn^2 / (Cn A)^2 : 0, max_fs > 0 ?
            // |Fs|^2 / max_fs^2 : 0).
            GMDEM_EACH {
                const __m512d fn_max = c8(g).fn_max;
                const __mmask8 tension =
                    static_cast<__mmask8>(holds[g] & _mm512_cmp_pd_mask(fn[g], zero, _CMP_LT_OQ) &
                                          _mm512_cmp_pd_mask(fn_max, zero, _CMP_GT_OQ));
                const __mmask8 shear_ok =
                    static_cast<__mmask8>(holds[g] & _mm512_cmp_pd_mask(max_fs[g], zero, _CMP_GT_OQ));
                if (lazy_util) {
                    max_un_num =
                        _mm512_mask_max_pd(max_un_num, tension, _mm512_mul_pd(fn[g], fn[g]), max_un_num);
                    max_us_num = _mm512_mask_max_pd(max_us_num, shear_ok, fs2[g], max_us_num);
                } else if (holds[g]) {
                    const __m512d un_sq = _mm512_maskz_div_pd(tension, _mm512_mul_pd(fn[g], fn[g]),
                                                              _mm512_mul_pd(fn_max, fn_max));
                    const __m512d us_sq =
                        _mm512_maskz_div_pd(shear_ok, fs2[g], _mm512_mul_pd(max_fs[g], max_fs[g]));
                    max_util = _mm512_mask_max_pd(max_util, holds[g], std_max8(un_sq, us_sq), max_util);
                }
            }
        } else {
            // ElastoplasticLaw::compute: elongation e = -un, elastic trial K0 (e - u_p); in tension, where
            // the trial is above the backbone F_b(e), back onto it and u_p = max(u_p, e - F_b / K0).
            __m512d e[G], up[G], trial[G], fb[G], tension[G], max_fs[G];
            __mmask8 pulled[G], curved[G];
            GMDEM_EACH {
                const auto& [kn, ks, fn_max, fs_max, tan_phi, fy, uy, expo, kh, up_yield, up_break, kd, drop,
                             harden] = c8(g);
                e[g] = _mm512_xor_pd(un[g], sign_bit);
                up[g] = _mm512_load_pd(a.plastic + slot0[g]);
                trial[g] = _mm512_mul_pd(kn, _mm512_sub_pd(e[g], up[g]));
                pulled[g] = static_cast<__mmask8>(bonded[g] & _mm512_cmp_pd_mask(trial[g], zero, _CMP_GT_OQ));
                // Backbone: e < u_y: Kn e (n = 1) or Fy (1 - ((u_y - e) / u_y)^n) (Jeon & Yoo 1997, n != 1);
                // else, x = e - u_y: max(0, Fy - Kd min(x, x_d) + Kh max(x - x_h, 0)).
                const __mmask8 pre = _mm512_cmp_pd_mask(e[g], uy, _CMP_LT_OQ);
                const __m512d x = _mm512_sub_pd(e[g], uy);
                const __m512d drawn = _mm512_sub_pd(fy, _mm512_mul_pd(kd, _mm512_min_pd(x, drop)));
                fb[g] = _mm512_max_pd(
                    _mm512_add_pd(drawn, _mm512_mul_pd(kh, _mm512_max_pd(_mm512_sub_pd(x, harden), zero))),
                    zero);
                fb[g] = _mm512_mask_mov_pd(fb[g], pre, _mm512_mul_pd(kn, e[g]));
                curved[g] =
                    static_cast<__mmask8>(pulled[g] & pre & _mm512_cmp_pd_mask(expo, one, _CMP_NEQ_UQ));
            }
            GMDEM_EACH {
                if (curved[g]) {
                    const Constants8& k = c8(g);
                    const __m512d base = _mm512_div_pd(_mm512_sub_pd(k.uy, e[g]), k.uy);
                    fb[g] =
                        _mm512_mask_mul_pd(fb[g], curved[g], k.fy, _mm512_sub_pd(one, power8(base, k.expo)));
                }
            }
            GMDEM_EACH {
                const auto& [kn, ks, fn_max, fs_max, tan_phi, fy, uy, expo, kh, up_yield, up_break, kd, drop,
                             harden] = c8(g);
                const __mmask8 flow =
                    static_cast<__mmask8>(pulled[g] & _mm512_cmp_pd_mask(trial[g], fb[g], _CMP_GT_OQ));
                tension[g] = _mm512_mask_mov_pd(trial[g], flow, fb[g]);
                up_new[g] = _mm512_mask_mov_pd(
                    up[g], flow, std_max8(up[g], _mm512_sub_pd(e[g], _mm512_div_pd(fb[g], kn))));
                fn[g] = _mm512_xor_pd(tension[g], sign_bit);
                // Breakage: T > Cn A (eq. 10), u_p past its limit, |Fs|^2 > max(0, Cs A + fn tan phi)^2 (eq.
                // 11).
                max_fs[g] = _mm512_add_pd(fs_max, _mm512_mul_pd(fn[g], tan_phi));
                const __m512d max_fs0 = _mm512_max_pd(max_fs[g], zero);
                const __mmask8 breaks =
                    _mm512_cmp_pd_mask(tension[g], fn_max, _CMP_GT_OQ) |
                    _mm512_cmp_pd_mask(up_new[g], up_break, _CMP_GT_OQ) |
                    _mm512_cmp_pd_mask(fs2[g], _mm512_mul_pd(max_fs0, max_fs0), _CMP_GT_OQ);
                holds[g] = static_cast<__mmask8>(bonded[g] & ~breaks);
            }
            GMDEM_EACH {
                if (holds[g]) {  // u = max(tension's, (u_p - u_p,yield) / span, |Fs| / max_fs), each 0 if
                                 // undefined
                    const auto& [kn, ks, fn_max, fs_max, tan_phi, fy, uy, expo, kh, up_yield, up_break, kd,
                                 drop, harden] = c8(g);
                    const __m512d span = _mm512_sub_pd(up_break, up_yield);
                    // tension's: span <= 0 && u_y > 0 ? max(0, e) / u_y : Cn A > 0 ? max(0, T) / (Cn A) : 0
                    const __mmask8 at_yield =
                        _mm512_cmp_pd_mask(span, zero, _CMP_LE_OQ) & _mm512_cmp_pd_mask(uy, zero, _CMP_GT_OQ);
                    const __m512d ut =
                        _mm512_mask_div_pd(_mm512_maskz_div_pd(_mm512_cmp_pd_mask(fn_max, zero, _CMP_GT_OQ),
                                                               _mm512_max_pd(tension[g], zero), fn_max),
                                           at_yield, _mm512_max_pd(e[g], zero), uy);
                    const __m512d upu =
                        _mm512_maskz_div_pd(_mm512_cmp_pd_mask(span, zero, _CMP_GT_OQ),
                                            _mm512_max_pd(_mm512_sub_pd(up_new[g], up_yield), zero), span);
                    const __m512d us = _mm512_maskz_div_pd(_mm512_cmp_pd_mask(max_fs[g], zero, _CMP_GT_OQ),
                                                           _mm512_sqrt_pd(fs2[g]), max_fs[g]);
                    const __m512d u = std_max8(std_max8(ut, upu), us);  // std::max({ut, up, us})
                    max_util = _mm512_mask_max_pd(max_util, holds[g], _mm512_mul_pd(u, u), max_util);
                }
            }
        }
        // Force on the owner: -(n fn) - Fs (zero for a broken pair that is apart); the partner gets minus it.
        Vec8 f[G];
        GMDEM_EACH {
            f[g] = {
                _mm512_maskz_mov_pd(
                    holds[g], _mm512_sub_pd(_mm512_xor_pd(_mm512_mul_pd(n8[g].x, fn[g]), sign_bit), s[g].x)),
                _mm512_maskz_mov_pd(
                    holds[g], _mm512_sub_pd(_mm512_xor_pd(_mm512_mul_pd(n8[g].y, fn[g]), sign_bit), s[g].y)),
                _mm512_maskz_mov_pd(
                    holds[g], _mm512_sub_pd(_mm512_xor_pd(_mm512_mul_pd(n8[g].z, fn[g]), sign_bit), s[g].z))};
        }
        GMDEM_EACH {
            _mm512_mask_store_pd(shear + v0[g], holds[g], s[g].x);
            _mm512_mask_store_pd(shear + v0[g] + 8, holds[g], s[g].y);
            _mm512_mask_store_pd(shear + v0[g] + 16, holds[g], s[g].z);
            if constexpr (K::kPlastic) _mm512_mask_store_pd(a.plastic + slot0[g], holds[g], up_new[g]);
            if constexpr (K::kMoments) {
                _mm512_mask_store_pd(a.moment + v0[g], holds[g], mom[g].x);
                _mm512_mask_store_pd(a.moment + v0[g] + 8, holds[g], mom[g].y);
                _mm512_mask_store_pd(a.moment + v0[g] + 16, holds[g], mom[g].z);
            }
            // 0 where no bond holds (lanes done below overwrite theirs)
            _mm512_mask_store_pd(own_r[g], own_lanes[g], f[g].x);
            _mm512_mask_store_pd(own_r[g] + 8, own_lanes[g], f[g].y);
            _mm512_mask_store_pd(own_r[g] + 16, own_lanes[g], f[g].z);
        }
        GMDEM_EACH {
            const __mmask8 apart =
                static_cast<__mmask8>(separated[g] & _mm512_cmp_pd_mask(un[g], zero, _CMP_LT_OQ));
            const __mmask8 written = static_cast<__mmask8>(holds[g] | apart);
            const __m256i back =
                _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a.back_entry + slot0[g]));
            const Vec8 fb = {_mm512_xor_pd(f[g].x, sign_bit), _mm512_xor_pd(f[g].y, sign_bit),
                             _mm512_xor_pd(f[g].z, sign_bit)};
            if constexpr (Rot) {
                // bond_torque_on_a/b (reference_kernel.hpp): (n x F) (r - un/2) -+ the moment on B, with the
                // frame's n; 0 where no bond holds (a pair apart has no force; lanes without a bond may hold
                // NaN here).
                const Vec8 nf = cross8(n8[g], f[g]);
                const __m512d half_un = _mm512_mul_pd(half, un[g]);
                const __m512d la = _mm512_sub_pd(ra[g], half_un);
                const __mmask8 h = holds[g];
                Vec8 ta = {_mm512_mul_pd(nf.x, la), _mm512_mul_pd(nf.y, la), _mm512_mul_pd(nf.z, la)};
                Vec8 tb = ta;  // equal spheres: equal lever arms
                if (!a.uniform_radius) {
                    const __m512d lb = _mm512_sub_pd(rb[g], half_un);
                    tb = {_mm512_mul_pd(nf.x, lb), _mm512_mul_pd(nf.y, lb), _mm512_mul_pd(nf.z, lb)};
                }
                if constexpr (K::kMoments) {
                    const Vec8& m = mom[g];
                    ta = {_mm512_sub_pd(ta.x, m.x), _mm512_sub_pd(ta.y, m.y), _mm512_sub_pd(ta.z, m.z)};
                    tb = {_mm512_add_pd(tb.x, m.x), _mm512_add_pd(tb.y, m.y), _mm512_add_pd(tb.z, m.z)};
                }
                ta = {_mm512_maskz_mov_pd(h, ta.x), _mm512_maskz_mov_pd(h, ta.y),
                      _mm512_maskz_mov_pd(h, ta.z)};
                tb = {_mm512_maskz_mov_pd(h, tb.x), _mm512_maskz_mov_pd(h, tb.y),
                      _mm512_maskz_mov_pd(h, tb.z)};
                _mm512_mask_store_pd(own_t_r[g], own_lanes[g], ta.x);
                _mm512_mask_store_pd(own_t_r[g] + 8, own_lanes[g], ta.y);
                _mm512_mask_store_pd(own_t_r[g] + 16, own_lanes[g], ta.z);
                store_vec3_lanes(f_back, back, written, fb.x, fb.y, fb.z, t_back, tb.x, tb.y, tb.z);
            } else {
                store_vec3_lanes(f_back, back, written, fb.x, fb.y, fb.z);
            }
            unsigned rest = static_cast<unsigned>(b[g].valid & ~written) & 0xFFu;
            while (rest) {
                const unsigned l = static_cast<unsigned>(std::countr_zero(rest));
                rest &= rest - 1;
                const std::size_t slot = slot0[g] + l;
                scalar_lane<K, Rot>(a, slot, static_cast<std::uint32_t>(i0[g] + l), a.partner[slot],
                                    cst[Uniform ? 0 : slot], own_r[g] + l, Rot ? own_t_r[g] + l : nullptr,
                                    out);
            }
        }
    };

    // kSlotGroup slots at a time in list order (entry ci, slot r), the remainder in one smaller group.
    std::size_t ci = 0, r = 0;
    auto group = [&]<int G>(std::integral_constant<int, G>) GMDEM_AVX512 {
        std::size_t cis[G], rs[G];
        for (int g = 0; g < G; ++g) {
            cis[g] = ci;
            rs[g] = r;
            if (++r == S) r = 0, ++ci;
        }
        slots(cis, rs);
    };
    static_assert(kSlotGroup >= 1 && kSlotGroup <= 3, "the remainder below covers groups of at most 3");
    std::size_t left = count * S;
    for (; left >= kSlotGroup; left -= kSlotGroup) group(std::integral_constant<int, kSlotGroup>{});
    if constexpr (kSlotGroup > 2)
        if (left == 2) group(std::integral_constant<int, 2>{});
    if (left == 1) group(std::integral_constant<int, 1>{});
    double util = _mm512_reduce_max_pd(max_util);
    if (lazy_util) {
        const double un_den = cst[0].fn_max * cst[0].fn_max, us_den = cst[0].fs_max * cst[0].fs_max;
        const double un_max = _mm512_reduce_max_pd(max_un_num), us_max = _mm512_reduce_max_pd(max_us_num);
        if (un_max > 0 && un_den > 0) util = std::max(util, un_max / un_den);
        if (us_max > 0 && us_den > 0) util = std::max(util, us_max / us_den);
    }
    out.utilization_sq = std::max(out.utilization_sq, util);
}
#undef GMDEM_EACH

template <class K>
GMDEM_AVX512 void bond_sweep(const SlotBondArgs& a, const std::uint32_t* chunks, std::size_t count,
                             const std::uint8_t* lane_mask, bool want, double* own, double* own_t,
                             const std::uint32_t* own_entry, BondSweepStats& out) {
    const bool rot = a.wx != nullptr;
    if (a.uniform_constants) {
        if (rot)
            bond_sweep<K, true, true>(a, chunks, count, lane_mask, want, own, own_t, own_entry, out);
        else
            bond_sweep<K, true, false>(a, chunks, count, lane_mask, want, own, own_t, own_entry, out);
    } else {
        if (rot)
            bond_sweep<K, false, true>(a, chunks, count, lane_mask, want, own, own_t, own_entry, out);
        else
            bond_sweep<K, false, false>(a, chunks, count, lane_mask, want, own, own_t, own_entry, out);
    }
}
}  // namespace

GMDEM_AVX512 void brittle_bond_sweep(const SlotBondArgs& a, const std::uint32_t* chunks, std::size_t count,
                                     const std::uint8_t* lane_mask, bool want, double* own, double* own_t,
                                     const std::uint32_t* own_entry, BondSweepStats& out) {
    bond_sweep<BrittleSweep>(a, chunks, count, lane_mask, want, own, own_t, own_entry, out);
}

GMDEM_AVX512 void brittle_moments_bond_sweep(const SlotBondArgs& a, const std::uint32_t* chunks,
                                             std::size_t count, const std::uint8_t* lane_mask, bool want,
                                             double* own, double* own_t, const std::uint32_t* own_entry,
                                             BondSweepStats& out) {
    if (a.uniform_constants)
        bond_sweep<MomentSweep, true, true>(a, chunks, count, lane_mask, want, own, own_t, own_entry, out);
    else
        bond_sweep<MomentSweep, false, true>(a, chunks, count, lane_mask, want, own, own_t, own_entry, out);
}

GMDEM_AVX512 void elastoplastic_bond_sweep(const SlotBondArgs& a, const std::uint32_t* chunks,
                                           std::size_t count, const std::uint8_t* lane_mask, bool want,
                                           double* own, double* own_t, const std::uint32_t* own_entry,
                                           BondSweepStats& out) {
    bond_sweep<PlasticSweep>(a, chunks, count, lane_mask, want, own, own_t, own_entry, out);
}

namespace {
template <bool Rot>
GMDEM_AVX512 double sum_and_integrate(const SumIntegrateArgs& args, const std::uint32_t* chunks,
                                      std::size_t count, const double* own, const double* own_t,
                                      const std::uint32_t* own_entry, const std::uint32_t* back_entry) {
    // A local copy: the stores below cannot alias it, so its pointers stay in registers across the loop.
    const SumIntegrateArgs a = args;
    const __m512d dt = _mm512_set1_pd(a.dt), zero = _mm512_setzero_pd();
    const __m512d c_visc = _mm512_set1_pd(a.viscous_damping_per_s);
    const Damping8 damp = damping8(a.dt, a.local_damping);
    const bool damping = a.local_damping != 0;
    const std::size_t n = a.n, S = a.owned_slots, Q = a.back_slots;
    const double* f_back = a.f_back;  // read only: each bond rewrites its entry every step
    __m512d vmax2 = zero;
    for (std::size_t ci = 0; ci < count; ++ci) {
        const std::size_t c = chunks[ci], i0 = c * 8;
        const __mmask8 live = tail_mask(i0, n);
        if (ci + kAhead < count) {
            const std::size_t ba = back_entry[ci + kAhead];
            for (std::size_t k = 0; k < Q * 24; k += 8) prefetch(f_back + ba * Q * 24 + k);
            if constexpr (Rot)
                for (std::size_t k = 0; k < Q * 24; k += 8) prefetch(a.t_back + ba * Q * 24 + k);
        }
        // The reference order: bonds the sphere is the partner of, then its own. Every bond writes its back
        // entry each step; a lane without a q-th back entry holds what an earlier chunk of the ring left
        // there and is read as +0 (no bond, nothing added: a sum that starts at +0 is unchanged by +0).
        __m512d sx = zero, sy = zero, sz = zero, qx = zero, qy = zero, qz = zero;
        const double* e = f_back + back_entry[ci] * Q * 24;
        const double* te = Rot ? a.t_back + back_entry[ci] * Q * 24 : nullptr;
        const std::uint8_t* lanes = a.back_lanes + c * Q;
        for (std::size_t q = 0; q < Q; ++q, e += 24) {
            const __mmask8 m = lanes[q];
            sx = _mm512_add_pd(sx, _mm512_maskz_load_pd(m, e));
            sy = _mm512_add_pd(sy, _mm512_maskz_load_pd(m, e + 8));
            sz = _mm512_add_pd(sz, _mm512_maskz_load_pd(m, e + 16));
            if constexpr (Rot) {
                qx = _mm512_add_pd(qx, _mm512_maskz_load_pd(m, te));
                qy = _mm512_add_pd(qy, _mm512_maskz_load_pd(m, te + 8));
                qz = _mm512_add_pd(qz, _mm512_maskz_load_pd(m, te + 16));
                te += 24;
            }
        }
        const std::int32_t xi = a.cross_index == nullptr ? -1 : a.cross_index[c];
        // Own slot r's entry of own (forces) or own_t (torques), the cross bonds' in their lanes, added to
        // the sum.
        auto add_own = [&](__m512d& x, __m512d& y, __m512d& z, const double* own_arr, const double* cross_arr,
                           std::size_t r) GMDEM_AVX512 {
            const double* e = own_arr + (own_entry[ci] * S + r) * 24;
            __m512d ox = _mm512_load_pd(e), oy = _mm512_load_pd(e + 8), oz = _mm512_load_pd(e + 16);
            if (xi >= 0) {
                const __mmask8 m = a.cross_mask[c * S + r];
                const double* cx = cross_arr + (static_cast<std::size_t>(xi) * S + r) * 24;
                ox = _mm512_mask_load_pd(ox, m, cx);
                oy = _mm512_mask_load_pd(oy, m, cx + 8);
                oz = _mm512_mask_load_pd(oz, m, cx + 16);
            }
            x = _mm512_add_pd(x, ox);
            y = _mm512_add_pd(y, oy);
            z = _mm512_add_pd(z, oz);
        };
        for (std::size_t r = 0; r < S; ++r) {
            add_own(sx, sy, sz, own, a.cross_f, r);
            if constexpr (Rot) add_own(qx, qy, qz, own_t, a.cross_t, r);
        }
        if (a.extra) {  // then the probe's force, as the reference adds it to the bond sum
            const __mmask8 m = static_cast<__mmask8>(
                live & _mm_cmpneq_epi8_mask(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(a.extra + i0)),
                                            _mm_setzero_si128()));
            if (m) {
                sx = _mm512_mask_add_pd(sx, m, sx, _mm512_maskz_loadu_pd(m, a.extra_x + i0));
                sy = _mm512_mask_add_pd(sy, m, sy, _mm512_maskz_loadu_pd(m, a.extra_y + i0));
                sz = _mm512_mask_add_pd(sz, m, sz, _mm512_maskz_loadu_pd(m, a.extra_z + i0));
            }
        }
        _mm512_mask_storeu_pd(a.fx + i0, live, sx);
        _mm512_mask_storeu_pd(a.fy + i0, live, sy);
        _mm512_mask_storeu_pd(a.fz + i0, live, sz);
        if constexpr (Rot) {
            _mm512_mask_storeu_pd(a.tx + i0, live, qx);
            _mm512_mask_storeu_pd(a.ty + i0, live, qy);
            _mm512_mask_storeu_pd(a.tz + i0, live, qz);
        }
        // Integration (integrate_sphere, leapfrog_integrator.hpp), spheres that are not deferred.
        const __m128i g8 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a.group + i0));
        const __m128i d8 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a.deferred + i0));
        const __mmask8 go = static_cast<__mmask8>(live & _mm_cmpeq_epi8_mask(d8, _mm_setzero_si128()));
        if (!go) continue;
        const __mmask8 free = static_cast<__mmask8>(go & _mm_cmpeq_epi8_mask(g8, _mm_setzero_si128()));
        const __mmask8 kinematic = static_cast<__mmask8>(go & ~free);
        __m512d vx = _mm512_maskz_loadu_pd(live, a.vx + i0), vy = _mm512_maskz_loadu_pd(live, a.vy + i0),
                vz = _mm512_maskz_loadu_pd(live, a.vz + i0);
        // A free sphere's velocity (or spin) component from its force (torque) f: a = f inv - c v, damped,
        // v += a dt.
        auto advance = [&](__m512d& v, __m512d f, __m512d inv) GMDEM_AVX512 {
            __m512d acc = _mm512_sub_pd(_mm512_mul_pd(f, inv), _mm512_mul_pd(c_visc, v));
            if (damping) acc = damp8(acc, v, damp);
            v = _mm512_mask_add_pd(v, free, v, _mm512_mul_pd(acc, dt));
        };
        if (free) {
            const __m512d im = _mm512_maskz_loadu_pd(live, a.inv_mass + i0);
            advance(vx, sx, im);
            advance(vy, sy, im);
            advance(vz, sz, im);
        }
        if constexpr (Rot) {  // the same for the spin: free spheres from their torque, kinematic ones stop
            __m512d wx = _mm512_maskz_loadu_pd(live, a.wx + i0), wy = _mm512_maskz_loadu_pd(live, a.wy + i0),
                    wz = _mm512_maskz_loadu_pd(live, a.wz + i0);
            if (free) {
                const __m512d ii = _mm512_maskz_loadu_pd(live, a.inv_inertia + i0);
                advance(wx, qx, ii);
                advance(wy, qy, ii);
                advance(wz, qz, ii);
            }
            wx = _mm512_mask_mov_pd(wx, kinematic, zero);
            wy = _mm512_mask_mov_pd(wy, kinematic, zero);
            wz = _mm512_mask_mov_pd(wz, kinematic, zero);
            _mm512_mask_storeu_pd(a.wx + i0, go, wx);
            _mm512_mask_storeu_pd(a.wy + i0, go, wy);
            _mm512_mask_storeu_pd(a.wz + i0, go, wz);
        }
        if (kinematic) {
            const __m256i gi = _mm256_mullo_epi32(_mm256_cvtepu8_epi32(g8), _mm256_set1_epi32(3));
            const double* gv = reinterpret_cast<const double*>(a.group_velocity);
            vx = _mm512_mask_i32gather_pd(vx, kinematic, gi, gv + 0, 8);
            vy = _mm512_mask_i32gather_pd(vy, kinematic, gi, gv + 1, 8);
            vz = _mm512_mask_i32gather_pd(vz, kinematic, gi, gv + 2, 8);
        }
        const __m512d x = _mm512_add_pd(_mm512_maskz_loadu_pd(live, a.x + i0), _mm512_mul_pd(vx, dt));
        const __m512d y = _mm512_add_pd(_mm512_maskz_loadu_pd(live, a.y + i0), _mm512_mul_pd(vy, dt));
        const __m512d z = _mm512_add_pd(_mm512_maskz_loadu_pd(live, a.z + i0), _mm512_mul_pd(vz, dt));
        _mm512_mask_storeu_pd(a.vx + i0, go, vx);
        _mm512_mask_storeu_pd(a.vy + i0, go, vy);
        _mm512_mask_storeu_pd(a.vz + i0, go, vz);
        _mm512_mask_storeu_pd(a.x + i0, go, x);
        _mm512_mask_storeu_pd(a.y + i0, go, y);
        _mm512_mask_storeu_pd(a.z + i0, go, z);
        const __m512d v2 =
            _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(vx, vx), _mm512_mul_pd(vy, vy)), _mm512_mul_pd(vz, vz));
        vmax2 = _mm512_mask_max_pd(vmax2, go, v2, vmax2);
    }
    return _mm512_reduce_max_pd(vmax2);
}
}  // namespace

GMDEM_AVX512 double sum_and_integrate(const SumIntegrateArgs& a, const std::uint32_t* chunks,
                                      std::size_t count, const double* own, const double* own_t,
                                      const std::uint32_t* own_entry, const std::uint32_t* back_entry) {
    if (a.wx != nullptr) return sum_and_integrate<true>(a, chunks, count, own, own_t, own_entry, back_entry);
    return sum_and_integrate<false>(a, chunks, count, own, own_t, own_entry, back_entry);
}

}  // namespace simd

#else  // no AVX-512 kernels in this build: the model never calls them

bool simd_kernels_supported() {
    return false;
}

namespace simd {
void brittle_bond_sweep(const SlotBondArgs&, const std::uint32_t*, std::size_t, const std::uint8_t*, bool,
                        double*, double*, const std::uint32_t*, BondSweepStats&) {}
void elastoplastic_bond_sweep(const SlotBondArgs&, const std::uint32_t*, std::size_t, const std::uint8_t*,
                              bool, double*, double*, const std::uint32_t*, BondSweepStats&) {}
void brittle_moments_bond_sweep(const SlotBondArgs&, const std::uint32_t*, std::size_t, const std::uint8_t*,
                                bool, double*, double*, const std::uint32_t*, BondSweepStats&) {}
double sum_and_integrate(const SumIntegrateArgs&, const std::uint32_t*, std::size_t, const double*,
                         const double*, const std::uint32_t*, const std::uint32_t*) {
    return 0;
}
}  // namespace simd

#endif

}  // namespace gmdem
