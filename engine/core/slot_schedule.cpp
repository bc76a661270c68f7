#include "engine/core/slot_schedule.hpp"

#include <algorithm>

namespace gmdem {
namespace {

constexpr std::size_t K = SlotLayout::kChunk;
constexpr std::size_t kBlockChunks = SlotSchedule::kBlockChunks;

std::uint32_t partner_of(const SlotLayout& layout, std::size_t c, std::size_t r, std::size_t l) {
    return layout.partner[(c * layout.owned_slots + r) * K + l];
}

// Ranges of the threads' shares of the work (equal, or as ThreadBalance measured the threads' speeds): a bond
// is computed by its partner's range, a sphere's sum by its own; a bond between two ranges costs its thread
// about 1.6 times a bond inside one (remote data). Split once with every bond alike, then again with the
// bonds that split made cross weighted.
std::vector<std::size_t> thread_ranges(const SlotLayout& layout, const std::vector<std::uint32_t>& order,
                                       const std::vector<double>& share, std::size_t spheres, std::size_t T) {
    const std::size_t chunks = layout.chunks, S = layout.owned_slots;
    auto split = [&](const std::vector<double>& work) {
        double total = 0;
        for (std::size_t q = 0; q < chunks; ++q) total += work[order[q]];
        std::vector<std::size_t> range(T + 1, chunks);
        range[0] = 0;
        double acc = 0, upto = share[0];
        for (std::size_t q = 0, t = 1; q < chunks && t < T; ++q) {
            acc += work[order[q]];
            while (t < T && acc >= total * upto) {
                range[t++] = q + 1;
                if (t < T) upto += share[t - 1];
            }
        }
        return range;
    };
    auto weights = [&](const std::vector<std::size_t>* range) {
        std::vector<std::uint32_t> at(chunks, 0);  // range of each chunk under *range
        if (range)
            for (std::size_t r = 0; r < T; ++r)
                for (std::size_t q = (*range)[r]; q < (*range)[r + 1]; ++q)
                    at[order[q]] = static_cast<std::uint32_t>(r);
        std::vector<double> work(chunks, 0);
        for (std::size_t c = 0; c < chunks; ++c) {
            work[c] += 0.4 * static_cast<double>(std::min(K, spheres - c * K));
            for (std::size_t r = 0; r < S; ++r)
                for (std::size_t l = 0; l < K; ++l)
                    if (const std::uint32_t b = partner_of(layout, c, r, l); b != SlotLayout::kNone)
                        work[b / K] += (range && at[b / K] != at[c]) ? 1.6 : 1.0;
        }
        return work;
    };
    std::vector<std::size_t> range = split(weights(nullptr));
    if (T > 1) range = split(weights(&range));
    return range;
}

// Where each chunk sits: its position in the pass, its range, and (filled by find_cross_bonds) the positions
// of its last in-range bond and of its first back entry.
struct ChunkPlaces {
    std::vector<std::uint32_t> pos, home, last, first;
    // Chunk c's block in the back-entry ring of its range.
    std::size_t back_block(const SlotSchedule& s, std::size_t c) const {
        return home[c] * s.back_ring + (pos[c] - s.range[home[c]]) % s.back_ring;
    }
};

// The bonds whose two spheres lie in different ranges; returns how many chunks own one.
std::size_t find_cross_bonds(SlotSchedule& s, const SlotLayout& layout, ChunkPlaces& at, std::size_t T) {
    const std::size_t chunks = layout.chunks, S = layout.owned_slots;
    s.cross_index.assign(chunks, -1);
    s.cross_in.resize(T);
    s.wait_for.resize(T);
    if (T > 1) s.cross.assign(chunks * S, 0);
    std::size_t n_cross = 0;
    for (std::size_t c = 0; c < chunks; ++c) {
        std::vector<std::uint8_t> lanes(T * S, 0);
        bool any = false;
        for (std::size_t r = 0; r < S; ++r)
            for (std::size_t l = 0; l < K; ++l) {
                const std::uint32_t b = partner_of(layout, c, r, l);
                if (b == SlotLayout::kNone) continue;
                const std::size_t cb = b / K, t = at.home[cb];
                if (t == at.home[c]) {
                    at.last[cb] = std::max(at.last[cb], at.pos[c]);
                    at.first[cb] = std::min(at.first[cb], at.pos[c]);
                    continue;
                }
                at.first[cb] =
                    std::min(at.first[cb], static_cast<std::uint32_t>(s.range[t]));  // before the pass
                lanes[t * S + r] = static_cast<std::uint8_t>(lanes[t * S + r] | (1u << l));
                s.cross[at.pos[c] * S + r] =
                    static_cast<std::uint8_t>(s.cross[at.pos[c] * S + r] | (1u << l));
                any = true;
            }
        if (!any) continue;
        s.cross_index[c] = static_cast<std::int32_t>(n_cross++);
        for (std::size_t t = 0; t < T; ++t) {
            if (std::all_of(lanes.begin() + t * S, lanes.begin() + (t + 1) * S,
                            [](std::uint8_t m) { return m == 0; }))
                continue;
            SlotSchedule::CrossIn& in = s.cross_in[t];
            in.chunks.push_back(static_cast<std::uint32_t>(c));
            in.lanes.insert(in.lanes.end(), lanes.begin() + t * S, lanes.begin() + (t + 1) * S);
            in.entry.push_back(static_cast<std::uint32_t>(s.cross_index[c]));
            auto& w = s.wait_for[at.home[c]];
            if (std::find(w.begin(), w.end(), t) == w.end()) w.push_back(static_cast<std::uint32_t>(t));
        }
    }
    return n_cross;
}

// A chunk's owner forces wait in their ring from its position to its sum, its back entries from its first
// owner (or the start of the pass, for cross bonds) to its sum: the rings outlast that, with a block of
// margin (a block computes its bonds before it sums). Then each slot's entry in the back-entry ring.
void place_rings(SlotSchedule& s, const SlotLayout& layout, const ChunkPlaces& at) {
    const std::size_t chunks = layout.chunks, S = layout.owned_slots, Q = layout.back_slots;
    std::size_t delay = 0, lead = 0;
    for (std::size_t c = 0; c < chunks; ++c) {
        delay = std::max<std::size_t>(delay, at.last[c] - at.pos[c]);
        lead = std::max<std::size_t>(lead, at.pos[c] - at.first[c]);
    }
    auto round_up = [](std::size_t v) { return (v + kBlockChunks - 1) / kBlockChunks * kBlockChunks; };
    s.ring = round_up(delay + 2 * kBlockChunks);
    s.back_ring = round_up(delay + lead + 2 * kBlockChunks);
    s.back_entry.assign(chunks * S * K, 0);
    for (std::size_t sl = 0; sl < s.back_entry.size(); ++sl) {
        const std::uint32_t b = layout.partner[sl];
        if (b == SlotLayout::kNone) continue;
        const std::size_t block = at.back_block(s, b / K);
        s.back_entry[sl] = static_cast<std::uint32_t>((block * Q + layout.back_rank[sl]) * 3 * K + b % K);
    }
}

// Each range's blocks of kBlockChunks positions, with the sums due after each.
void make_blocks(SlotSchedule& s, const std::vector<std::uint32_t>& order, const ChunkPlaces& at,
                 std::size_t chunks, std::size_t T) {
    std::vector<std::vector<std::uint32_t>> due(chunks);
    for (std::size_t c = 0; c < chunks; ++c) due[at.last[c]].push_back(static_cast<std::uint32_t>(c));
    s.blocks.resize(T);
    for (std::size_t r = 0; r < T; ++r) {
        bool waited = false;
        for (std::size_t q = s.range[r]; q < s.range[r + 1]; q += kBlockChunks) {
            SlotSchedule::Block b;
            b.bond_begin = static_cast<std::uint32_t>(q);
            b.bond_end = static_cast<std::uint32_t>(std::min(s.range[r + 1], q + kBlockChunks));
            b.sum_begin = static_cast<std::uint32_t>(s.sum_order.size());
            for (std::size_t t = b.bond_begin; t < b.bond_end; ++t)
                for (std::uint32_t c : due[t]) {
                    s.sum_order.push_back(c);
                    s.sum_entry.push_back(static_cast<std::uint32_t>((at.pos[c] - s.range[r]) % s.ring));
                    s.sum_back.push_back(static_cast<std::uint32_t>(at.back_block(s, c)));
                }
            b.sum_end = static_cast<std::uint32_t>(s.sum_order.size());
            b.wait = false;
            for (std::size_t t = b.bond_begin; t < b.bond_end && !waited; ++t)
                b.wait = waited = s.cross_index[order[t]] >= 0;
            s.blocks[r].push_back(b);
        }
    }
}

}  // namespace

SlotSchedule build_slot_schedule(const SlotLayout& layout, const std::vector<std::uint32_t>& order,
                                 const std::vector<double>& shares, const GroupReactionSums& reactions,
                                 std::size_t spheres, int threads, bool with_torques) {
    SlotSchedule s;
    s.threads = threads;
    const std::size_t chunks = layout.chunks, S = layout.owned_slots, Q = layout.back_slots;
    const std::size_t T = static_cast<std::size_t>(threads), per_chunk = S * 3 * K;
    s.range = thread_ranges(layout, order, shares, spheres, T);
    ChunkPlaces at;
    at.pos.resize(chunks);
    at.home.resize(chunks);
    at.last.resize(chunks);
    for (std::size_t r = 0; r < T; ++r)
        for (std::size_t q = s.range[r]; q < s.range[r + 1]; ++q) {
            at.pos[order[q]] = static_cast<std::uint32_t>(q);
            at.home[order[q]] = static_cast<std::uint32_t>(r);
        }
    for (std::size_t c = 0; c < chunks; ++c) at.last[c] = at.pos[c];
    at.first = at.pos;
    const std::size_t n_cross = find_cross_bonds(s, layout, at, T);
    s.done = std::make_unique<SlotSchedule::DoneFlag[]>(T);
    // The group reaction windows wholly inside a range are summed by its thread at the end of its pass.
    s.reaction_windows.resize(T);
    s.reaction_in_pass.assign(reactions.windows(), 0);
    for (std::size_t r = 0; r < T; ++r) {
        s.reaction_windows[r] = reactions.windows_inside(s.range[r] * K, s.range[r + 1] * K);
        for (std::uint32_t w : s.reaction_windows[r]) s.reaction_in_pass[w] = 1;
    }
    place_rings(s, layout, at);
    make_blocks(s, order, at, chunks, T);
    s.cross_f.assign(n_cross * per_chunk, 0);
    s.own_f.assign(T, KernelVector<double>(s.ring * per_chunk, 0));
    s.f_back.assign(T * s.back_ring * Q * 3 * K, 0);
    if (with_torques) {
        s.cross_t.assign(s.cross_f.size(), 0);
        s.own_t.assign(T, KernelVector<double>(s.ring * per_chunk, 0));
        s.t_back.assign(s.f_back.size(), 0);
    }
    return s;
}

std::size_t SlotSchedule::memory_bytes() const {
    auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
    std::size_t b = 0;
    for (const auto* v : {&f_back, &t_back, &cross_f, &cross_t}) b += bytes(*v);
    b += bytes(back_entry) + bytes(sum_back);
    for (const auto& in : cross_in) b += bytes(in.chunks) + bytes(in.lanes) + bytes(in.entry);
    for (const auto& v : own_f) b += bytes(v);
    for (const auto& v : own_t) b += bytes(v);
    return b + bytes(cross) + bytes(sum_order) + bytes(sum_entry);
}

}  // namespace gmdem
