// SlotLayout (engine/core/slot_layout.hpp): where each bond of a small hand-made list lands.
#include "engine/core/slot_layout.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace gmdem {
namespace {

// 10 spheres (two chunks of 8), bonds (0,1) (0,2) (1,2) (2,9): sphere 0 owns two bonds, 1 and 2 one each;
// sphere 1 is the partner of one bond, 2 of two, 9 of one.
SlotLayout small_layout() {
    SlotLayout l;
    l.build(10, {0, 0, 1, 2}, {1, 2, 2, 9});
    return l;
}

TEST(SlotLayout, PutsEachSpheresBondsInItsSlotsInBondOrder) {
    const SlotLayout l = small_layout();
    ASSERT_TRUE(l.usable);
    EXPECT_EQ(l.chunks, 2u);
    EXPECT_EQ(l.owned_slots, 2u);
    EXPECT_EQ(l.back_slots, 2u);
    EXPECT_EQ(l.partner[l.slot(0, 0)], 1u);
    EXPECT_EQ(l.partner[l.slot(0, 1)], 2u);
    EXPECT_EQ(l.partner[l.slot(1, 0)], 2u);
    EXPECT_EQ(l.partner[l.slot(2, 0)], 9u);
    EXPECT_EQ(l.partner[l.slot(1, 1)], SlotLayout::kNone);
    // Ranks among the partner's back entries, in bond order: sphere 2 is the partner of (0,2) first, then
    // (1,2).
    EXPECT_EQ(l.back_rank[l.slot(0, 1)], 0u);
    EXPECT_EQ(l.back_rank[l.slot(1, 0)], 1u);
    EXPECT_EQ(l.back_rank[l.slot(2, 0)], 0u);
}

TEST(SlotLayout, MarksTheLanesThatHaveEachBackEntry) {
    const SlotLayout l = small_layout();
    const std::size_t Q = l.back_slots;
    ASSERT_EQ(l.back_lanes.size(), l.chunks * Q);
    EXPECT_EQ(l.back_lanes[0 * Q + 0], (1u << 1) | (1u << 2));  // spheres 1 and 2 have a first back entry
    EXPECT_EQ(l.back_lanes[0 * Q + 1], 1u << 2);                // only sphere 2 a second
    EXPECT_EQ(l.back_lanes[1 * Q + 0], 1u << (9 % 8));          // sphere 9, lane 1 of chunk 1
    EXPECT_EQ(l.back_lanes[1 * Q + 1], 0u);
}

TEST(SlotLayout, RefusesAnUnsortedList) {
    SlotLayout l;
    l.build(3, {1, 0}, {2, 1});
    EXPECT_FALSE(l.usable);
    EXPECT_TRUE(l.back_lanes.empty());
}

}  // namespace
}  // namespace gmdem
