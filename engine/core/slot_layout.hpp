#pragma once
// Bond layout of the fast kernels (bond_kernel.hpp). Each bond k is owned by its sphere a = bond_a[k] and
// lives in one slot of a: slot r of a is a's r-th own bond in bond order. Spheres are grouped in chunks of 8
// (one AVX-512 vector of doubles) and a chunk's data is contiguous, slot after slot ("chunk-major"):
//   slot (a, r)        -> ((a / 8) S + r) 8 + a % 8           partner, status, per-slot constants
//   vector (a, r, x|y|z) -> ((a / 8) S + r) 24 + {0, 8, 16} + a % 8   shear history, force on the owner
// so one chunk's bonds are a single stream of memory, whatever the number of slots S.
//
// The force a bond puts on its partner b goes to b's own "back" entries, (b, q) for the q-th bond b is the
// partner of (back_rank), at (block of b's chunk) Q 24 + q 24 + {0, 8, 16} + b % 8, already negated, in a
// ring of recent chunks the kernels' schedule places (slot_schedule.hpp). A sphere's force is then the sum of
// its Q back entries and its S own slots, in that order, read sequentially: with the bond list sorted by
// (a, b), a < b (the specimens' order), that is the reference kernel's order (all bonds in ascending bond
// index) exactly, so the fast kernels are bit-identical to it. Every bond rewrites its back entry each step
// and the sums read only the entries back_lanes marks (the ring's others hold stale values), so a missing
// bond adds nothing.
//
// In a lattice numbered row by row the partners of consecutive spheres' r-th bonds are consecutive spheres
// (a fixed offset along a row), so the kernels load them with unit-stride loads, not index gathers.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "engine/core/aligned_vector.hpp"

namespace gmdem {

struct SlotLayout {
    static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    static constexpr std::size_t kChunk = 8;  // spheres per SIMD chunk (8 doubles of AVX-512)

    std::size_t n = 0, n_pad = 0, chunks = 0;
    std::size_t owned_slots = 0;          // S: most bonds one sphere owns
    std::size_t back_slots = 0;           // Q: most bonds one sphere is the partner of
    bool usable = true;                   // the bond list is sorted by (a, b) with a < b: these kernels apply
    KernelVector<std::uint32_t> partner;  // [slot(a, r)]: b, or kNone
    KernelVector<std::uint8_t> back_rank;  // [slot(a, r)]: q, the bond's rank among b's back entries
    KernelVector<std::uint8_t>
        back_lanes;  // [chunk Q + q]: bit l when sphere chunk 8 + l has a q-th back entry
    std::vector<std::uint32_t> slot_of_bond;  // [k]: slot(a, r)

    std::size_t slot(std::size_t a, std::size_t r) const {
        return ((a / kChunk) * owned_slots + r) * kChunk + a % kChunk;
    }
    // Index of component 0 (x) of slot s's 3-vector; y and z follow at +8 and +16.
    static std::size_t vec3_of_slot(std::size_t s) { return (s / kChunk) * 3 * kChunk + s % kChunk; }
    std::size_t slots() const { return chunks * owned_slots * kChunk; }
    std::size_t back_entries() const { return chunks * back_slots * kChunk; }

    // Sets usable = false (and builds nothing) when the list is not sorted with a < b.
    void build(std::size_t n_particles, const std::vector<std::uint32_t>& a,
               const std::vector<std::uint32_t>& b) {
        n = n_particles;
        n_pad = (n + kChunk - 1) / kChunk * kChunk;
        chunks = n_pad / kChunk;
        const std::size_t nb = a.size();
        usable = true;
        for (std::size_t k = 0; k < nb; ++k) {
            if (a[k] >= n || b[k] >= n) throw std::invalid_argument("bond list: sphere index out of range");
            const bool sorted = k == 0 || a[k - 1] < a[k] || (a[k - 1] == a[k] && b[k - 1] < b[k]);
            usable = usable && a[k] < b[k] && sorted;
        }
        partner.clear();
        back_rank.clear();
        back_lanes.clear();
        slot_of_bond.clear();
        owned_slots = back_slots = 0;
        if (!usable) return;
        std::vector<std::uint32_t> owned(n, 0), backs(n, 0);
        for (std::size_t k = 0; k < nb; ++k) {
            owned_slots = std::max<std::size_t>(owned_slots, ++owned[a[k]]);
            back_slots = std::max<std::size_t>(back_slots, ++backs[b[k]]);
        }
        if (back_slots > 255) {  // ranks are bytes; no lattice comes near
            usable = false;
            owned_slots = back_slots = 0;
            return;
        }
        if (static_cast<double>(std::max(slots(), back_entries())) * 3.0 >= 4294967295.0)
            throw std::invalid_argument("specimen too large for the slot layout");
        partner.assign(slots(), kNone);
        back_rank.assign(slots(), 0);
        back_lanes.assign(chunks * back_slots, 0);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t q = 0; q < backs[i]; ++q)
                back_lanes[(i / kChunk) * back_slots + q] |= static_cast<std::uint8_t>(1u << (i % kChunk));
        slot_of_bond.assign(nb, 0);
        std::fill(owned.begin(), owned.end(), 0);
        std::fill(backs.begin(), backs.end(), 0);
        for (std::size_t k = 0; k < nb; ++k) {  // ascending k: slots and back entries in bond order
            const std::uint32_t ia = a[k], ib = b[k];
            const std::size_t s = slot(ia, owned[ia]++);
            const std::size_t q = backs[ib]++;
            partner[s] = ib;
            back_rank[s] = static_cast<std::uint8_t>(q);
            slot_of_bond[k] = static_cast<std::uint32_t>(s);
        }
    }

    std::size_t memory_bytes() const {
        return (partner.capacity() + slot_of_bond.capacity()) * sizeof(std::uint32_t) + back_rank.capacity() +
               back_lanes.capacity();
    }
};

}  // namespace gmdem
