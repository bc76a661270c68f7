#pragma once
// The slot kernels' plan for one step on T threads (slot_kernel.hpp runs it).
//
// One pass over the chunks in the pass order (sphere order), block by block: a block's bonds, then the sums
// and integration of the chunks whose last bond that was (a chunk is summed right after the last chunk owning
// one of its bonds, so no sphere moves before every bond that reads it is computed). The forces on the owners
// and on the partners ("back entries") live only in rings of recent chunks that stay in cache (a block for
// the owners; about one row, or one layer of a multi-layer sheet, for the partners).
// On T threads the order is cut into T ranges, one per thread, of the threads' shares of the work (equal at
// first, then as ThreadBalance measures the cores' speeds, thread_balance.hpp). A "cross" bond joins two
// ranges: the thread of its partner's range computes it first thing, before its own spheres move, and flags
// that it is done; the thread of its owner's range waits for that flag (set long before, normally) before its
// first block holding such an owner. No barrier inside a step. Every bond's result and every sum's order are
// independent of T and of the cut: bit-identical on any thread count and any shares.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/aligned_vector.hpp"
#include "engine/core/group_reaction_sums.hpp"
#include "engine/core/slot_layout.hpp"

namespace gmdem {

struct SlotSchedule {
    static constexpr std::size_t kBlockChunks = 32;  // blocks of the pass: 256 spheres

    struct Block {
        std::uint32_t bond_begin, bond_end;  // positions in the pass order
        std::uint32_t sum_begin, sum_end;    // entries of sum_order / sum_entry / sum_back
        bool wait;                           // holds owners of cross bonds: wait for their threads first
    };
    struct CrossIn {                        // the cross bonds one range's thread computes
        std::vector<std::uint32_t> chunks;  // their owners' chunks
        KernelVector<std::uint8_t> lanes;   // per entry and slot: the lanes whose partner is in this range
        std::vector<std::uint32_t> entry;   // per entry: the owner chunk's entry in cross_f
    };
    struct alignas(64) DoneFlag {
        std::atomic<std::uint64_t> step{~std::uint64_t{0}};
    };

    int threads = 0;                                   // 0: to be built
    std::vector<std::size_t> range;                    // T + 1 positions
    std::vector<std::vector<Block>> blocks;            // per range
    std::vector<std::uint32_t> sum_order;              // chunks, in the order their sums run
    std::vector<std::uint32_t> sum_entry;              // their entries in the owner-force ring
    std::vector<std::uint32_t> sum_back;               // their blocks in the back-entry ring
    std::size_t ring = 0, back_ring = 0;               // ring lengths [chunks], multiples of kBlockChunks
    KernelVector<std::uint8_t> cross;                  // per position and slot: cross lanes (empty: none)
    std::vector<std::int32_t> cross_index;             // per chunk: its entry in cross_f, or -1
    std::vector<CrossIn> cross_in;                     // per range
    std::vector<std::vector<std::uint32_t>> wait_for;  // per range: the ranges computing its cross bonds
    std::vector<std::vector<std::uint32_t>> reaction_windows;  // per range: group windows inside it
    std::vector<std::uint8_t> reaction_in_pass;      // per window: summed by a range's thread in the pass
    std::unique_ptr<DoneFlag[]> done;                // per range: the step its cross-in bonds are done for
    KernelVector<double> cross_f, cross_t;           // owner forces (torques) of the cross bonds
    std::vector<KernelVector<double>> own_f, own_t;  // per range: the ring of owner forces (torques)
    KernelVector<std::uint32_t> back_entry;  // per slot: index in f_back of the x of its partner's entry
    KernelVector<double> f_back, t_back;     // minus the owner's force; the torque on the partner

    // Bytes of the plan's arrays (BondedModel::memory_bytes).
    std::size_t memory_bytes() const;
};

// The plan for `threads` threads with these shares of the work (normalised, one per thread), for the spheres
// of `layout` in `order`; torque rings only when `with_torques`.
SlotSchedule build_slot_schedule(const SlotLayout& layout, const std::vector<std::uint32_t>& order,
                                 const std::vector<double>& shares, const GroupReactionSums& reactions,
                                 std::size_t spheres, int threads, bool with_torques);

}  // namespace gmdem
