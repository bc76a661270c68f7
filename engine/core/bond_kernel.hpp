#pragma once
// Which kernel advances a BondedModel (docs/model.md, Kernels). All three give bit-identical results (same
// operations in the same order, no fused multiply-add); they differ in speed only:
//   reference: the original scalar loop over the bond list, per-bond force buffers, CSR gather, integration;
//   scalar:    the slot layout (slot_layout.hpp), each bond by its law's scalar compute, the force sum fused
//              with the integration;
//   simd:      the slot layout with AVX-512 kernels (bond_kernel_avx512.cpp) where the law has one (the
//              paper's brittle law, the elastoplastic law and the laws that wrap them, rotations blocked or
//              free) and the CPU runs them; otherwise the scalar bonds and the AVX-512 sums.
// auto is simd; the environment variable GMDEM_KERNEL=reference|scalar|simd overrides auto (benchmarks,
// checks).
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/core/vec3.hpp"

namespace gmdem {

enum class BondKernel { Auto, Reference, Scalar, Simd };

// Below this many spheres + bonds a step runs on one thread (every kernel): waking a second thread costs more
// than it saves.
inline constexpr std::size_t kParallelFromWork = 5000;

const char* bond_kernel_name(BondKernel k);
BondKernel parse_bond_kernel(const std::string& name);  // throws std::invalid_argument
// Auto -> GMDEM_KERNEL if set, else Simd; any other value is returned unchanged.
BondKernel resolve_bond_kernel(BondKernel requested);
// The CPU runs the AVX-512 kernels (AVX-512 F/DQ/VL/BW) and they were compiled in.
bool simd_kernels_supported();

namespace simd {

// The slot layout (slot_layout.hpp) as the AVX-512 kernels read it. Indices are chunk-major: slot arrays are
// [chunk][slot][lane], 3-vector arrays [chunk][slot][x|y|z][lane].
struct SlotBondArgs {
    const double *x, *y, *z, *vx, *vy, *vz, *radius;
    const double *wx = nullptr, *wy = nullptr, *wz = nullptr;  // angular velocities; null: rotations blocked
    std::size_t n = 0, owned_slots = 0;
    bool uniform_radius = false;                // every sphere has radius[0]
    bool avoid_granular_ratcheting = true;      // shear kinematics (contact_kinematics.hpp)
    const std::uint32_t* partner = nullptr;     // per slot
    const std::uint32_t* back_entry = nullptr;  // per slot: index in f_back of the x of the partner's entry
    const void* constants = nullptr;            // the law's Constants, one (uniform) or one per slot
    bool uniform_constants = true;
    double* shear = nullptr;         // shear force history, 3-vector per slot
    double* plastic = nullptr;       // elastoplastic law: plastic elongation per slot [m]
    double* moment = nullptr;        // moment law: the bond moment, 3-vector per slot
    std::uint8_t* status = nullptr;  // BondStatus per slot
    double* f_back = nullptr;        // minus the force on the owner, at the partner's back entry (written)
    double* t_back = nullptr;        // with rotations: the torque on the partner, at the same entry (written)
    double dt = 0;
};

struct BondSweepStats {
    std::uint64_t broke = 0;
    double utilization_sq = 0;
};

// The bonds owned by the spheres of the listed chunks. With lane_mask (one byte per list entry and slot, bit
// l for lane l), only the lanes whose bit equals want. The force on the owner of the bond in list entry i,
// slot r, goes to own[(e S + r) 24 + {0, 8, 16} + lane] with e = own_entry[i], or e = i without own_entry
// (then every lane is written, 0 without a computed bond: a block-sized buffer that stays in cache; with
// own_entry only the computed lanes are written, as several threads share those entries). With rotations
// (a.wx set) the torque on the owner goes to own_t at the same place (bond_torque_on_a,
// reference_kernel.hpp), the partner's to a.t_back.
//   brittle: CohesiveBrittleLaw<false> (constants CohesiveBrittleLaw<false>::Constants);
//   elastoplastic: ElastoplasticLaw (its Constants, plastic elongations in a.plastic);
//   brittle_moments: CohesiveBrittleLaw<true>, rotations free (the bond moment in a.moment).
void brittle_bond_sweep(const SlotBondArgs& a, const std::uint32_t* chunks, std::size_t count,
                        const std::uint8_t* lane_mask, bool want, double* own, double* own_t,
                        const std::uint32_t* own_entry, BondSweepStats& out);
void elastoplastic_bond_sweep(const SlotBondArgs& a, const std::uint32_t* chunks, std::size_t count,
                              const std::uint8_t* lane_mask, bool want, double* own, double* own_t,
                              const std::uint32_t* own_entry, BondSweepStats& out);
void brittle_moments_bond_sweep(const SlotBondArgs& a, const std::uint32_t* chunks, std::size_t count,
                                const std::uint8_t* lane_mask, bool want, double* own, double* own_t,
                                const std::uint32_t* own_entry, BondSweepStats& out);

struct SumIntegrateArgs {
    double *x, *y, *z, *vx, *vy, *vz, *fx, *fy, *fz;
    const double* inv_mass = nullptr;
    // With rotations (wx set): angular velocities, torque sums (written) and 1 / moment of inertia.
    double *wx = nullptr, *wy = nullptr, *wz = nullptr, *tx = nullptr, *ty = nullptr, *tz = nullptr;
    const double* inv_inertia = nullptr;
    const std::uint8_t* group = nullptr;  // kinematic group, 0 = free (n_pad long)
    const std::uint8_t* deferred =
        nullptr;  // 1: force only, integrated after contacts and probe (n_pad long)
    const Vec3* group_velocity = nullptr;
    std::size_t n = 0, owned_slots = 0, back_slots = 0;
    const double* f_back = nullptr;  // 3-vector per back entry, written this step by the bonds (read here)
    const double* t_back = nullptr;  // with rotations: the torques, as f_back
    const std::uint8_t* back_lanes = nullptr;  // per chunk and back slot: lanes with an entry (others: +0)
    // Bonds computed before the pass (between two threads' ranges): their force on the owner, for the chunk
    // with cross_index c >= 0 at cross_f[(c S + r) 24 + ...], in the lanes cross_mask[chunk S + r] marks.
    const double* cross_f = nullptr;
    const double* cross_t = nullptr;  // with rotations: their torques on the owner, as cross_f
    const std::int32_t* cross_index = nullptr;
    const std::uint8_t* cross_mask = nullptr;
    // Forces added after the bonds' (the probe's), for the spheres with extra[i] != 0 (extra may be null).
    const double *extra_x = nullptr, *extra_y = nullptr, *extra_z = nullptr;
    const std::uint8_t* extra = nullptr;
    double dt = 0, local_damping = 0, viscous_damping_per_s = 0;
};

// Sums each sphere's back entries then own slots into f (with rotations the torques into t, the same way),
// integrates the spheres that are not deferred; returns the largest |v|^2 among the integrated spheres. For
// list entry i the owner forces are at own + own_entry[i] S 24 (the layout the bond sweeps write; torques at
// own_t + the same), the back entries at f_back + back_entry[i] Q 24, in the lanes back_lanes marks (the
// ring's other lanes hold stale values).
double sum_and_integrate(const SumIntegrateArgs& a, const std::uint32_t* chunks, std::size_t count,
                         const double* own, const double* own_t, const std::uint32_t* own_entry,
                         const std::uint32_t* back_entry);

}  // namespace simd
}  // namespace gmdem
