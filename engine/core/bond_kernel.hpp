#pragma once
// Which kernel advances a BondedModel (issue 7). All three give bit-identical results (same operations in the
// same order, no fused multiply-add); they differ in speed only:
//   reference: the original scalar loop over the bond list, per-bond force buffers, CSR gather, integration;
//   scalar:    the slot layout (slot_layout.hpp), each bond by its law's scalar compute, the force sum fused
//              with the integration;
//   simd:      the slot layout with AVX-512 kernels (bond_kernel_avx512.cpp) where the law has one (the paper's
//              brittle law and the laws that wrap it, rotations blocked) and the CPU runs them; otherwise scalar.
// auto is simd; the environment variable GMDEM_KERNEL=reference|scalar|simd overrides auto (benchmarks, checks).
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/core/vec3.hpp"

namespace gmdem {

enum class BondKernel { Auto, Reference, Scalar, Simd };

const char* bond_kernel_name(BondKernel k);
BondKernel parse_bond_kernel(const std::string& name);  // throws std::invalid_argument
// Auto -> GMDEM_KERNEL if set, else Simd; any other value is returned unchanged.
BondKernel resolve_bond_kernel(BondKernel requested);
// The CPU runs the AVX-512 kernels (AVX-512 F/DQ/VL/BW) and they were compiled in.
bool simd_kernels_supported();

namespace simd {

// Constants of the paper's brittle law as the AVX-512 kernel reads them (a copy of CohesiveBrittleLaw<false>::
// Constants' first members; static_asserts in bond_kernel_avx512.cpp keep the two in step).
struct BrittleBondArgs {
    const double *x, *y, *z, *vx, *vy, *vz, *radius;
    std::size_t n = 0, n_pad = 0, owned_slots = 0;
    const std::uint32_t* partner = nullptr;
    const void* constants = nullptr;  // CohesiveBrittleLaw<false>::Constants, one (uniform) or one per flat slot
    bool uniform_constants = true;
    double *sx, *sy, *sz;            // shear force history per flat slot
    std::uint8_t* status = nullptr;  // BondStatus per flat slot
    double *fx, *fy, *fz;            // force on the owner per flat slot (written)
    double dt = 0;
};

struct BondSweepStats {
    std::uint64_t broke = 0;
    double utilization_sq = 0;
};

// Bonds owned by spheres [8 chunk_begin, 8 chunk_end).
void brittle_bond_sweep(const BrittleBondArgs& a, std::size_t chunk_begin, std::size_t chunk_end, BondSweepStats& out);

struct SumIntegrateArgs {
    double *x, *y, *z, *vx, *vy, *vz, *fx, *fy, *fz;
    const double* inv_mass = nullptr;
    const std::uint8_t* group = nullptr;     // kinematic group, 0 = free
    const std::uint8_t* deferred = nullptr;  // 1: force only, integrated after contacts and probe
    const Vec3* group_velocity = nullptr;
    std::size_t n = 0, n_pad = 0, incident_slots = 0;
    const std::uint32_t* incident = nullptr;
    const double *bfx, *bfy, *bfz;  // per flat slot force on the owner
    std::size_t force_slots = 0;    // length of bfx, bfy, bfz
    double dt = 0, local_damping = 0, viscous_damping_per_s = 0;
};

// Sums each sphere's bond forces in incident order into f, integrates the spheres that are not deferred;
// returns the largest |v|^2 among the integrated spheres.
double sum_and_integrate(const SumIntegrateArgs& a, std::size_t chunk_begin, std::size_t chunk_end);

}  // namespace simd
}  // namespace gmdem
