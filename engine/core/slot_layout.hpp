#pragma once
// Bond layout of the fast kernels (issue 7): each bond k is owned by its sphere a = bond_a[k] and lives in one
// slot of a: slot r of sphere a is a's r-th own bond in ascending bond order, stored at flat index r * n_pad + a
// (slot-major, so a run of consecutive spheres reads consecutive memory for its r-th bonds). In a lattice
// numbered row by row the partners of consecutive spheres' r-th bonds are consecutive too (a fixed offset
// along a row), so the kernels load them with unit-stride loads instead of index gathers.
//
// Each sphere also lists its incident bonds in ascending bond order ("incident" slots, the reference kernel's
// CSR order), as (flat slot << 1) | (1 if the sphere is the bond's b side). Summing a sphere's bond forces in
// that order is exactly the reference kernel's sum, so the fast kernels are bit-identical to it.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace gmdem {

struct SlotLayout {
    static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    static constexpr std::size_t kChunk = 8;  // spheres per SIMD chunk (8 doubles of AVX-512); n_pad is a multiple

    std::size_t n = 0, n_pad = 0;
    std::size_t owned_slots = 0;     // S: most bonds one sphere owns
    std::size_t incident_slots = 0;  // Q: most bonds at one sphere
    std::vector<std::uint32_t> partner;       // [r * n_pad + a]: b of a's slot r, or kNone
    std::vector<std::uint32_t> incident;      // [q * n_pad + i]: (slot << 1) | i_is_b of i's q-th bond, or kNone
    std::vector<std::uint32_t> slot_of_bond;  // [k]: flat slot r * n_pad + a

    std::size_t slots() const { return owned_slots * n_pad; }

    void build(std::size_t n_particles, const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
        n = n_particles;
        n_pad = (n + kChunk - 1) / kChunk * kChunk;
        const std::size_t nb = a.size();
        std::vector<std::uint32_t> owned(n, 0), degree(n, 0);
        for (std::size_t k = 0; k < nb; ++k) {
            if (a[k] >= n || b[k] >= n || a[k] == b[k]) throw std::invalid_argument("bond list: bad sphere index");
            ++owned[a[k]];
            ++degree[a[k]];
            ++degree[b[k]];
        }
        owned_slots = nb ? *std::max_element(owned.begin(), owned.end()) : 0;
        incident_slots = nb ? *std::max_element(degree.begin(), degree.end()) : 0;
        if (static_cast<double>(std::max(owned_slots, std::size_t{1})) * static_cast<double>(n_pad) >= 2147483647.0)
            throw std::invalid_argument("specimen too large for the slot layout");
        partner.assign(owned_slots * n_pad, kNone);
        incident.assign(incident_slots * n_pad, kNone);
        slot_of_bond.assign(nb, 0);
        std::fill(owned.begin(), owned.end(), 0);
        std::fill(degree.begin(), degree.end(), 0);
        for (std::size_t k = 0; k < nb; ++k) {  // ascending k: slots and incident lists in bond order
            const std::uint32_t ia = a[k], ib = b[k];
            const std::size_t slot = owned[ia]++ * n_pad + ia;
            partner[slot] = ib;
            slot_of_bond[k] = static_cast<std::uint32_t>(slot);
            incident[degree[ia]++ * n_pad + ia] = static_cast<std::uint32_t>(slot << 1);
            incident[degree[ib]++ * n_pad + ib] = static_cast<std::uint32_t>((slot << 1) | 1u);
        }
    }

    std::size_t memory_bytes() const {
        return (partner.capacity() + incident.capacity() + slot_of_bond.capacity()) * sizeof(std::uint32_t);
    }
};

}  // namespace gmdem
