#include <gtest/gtest.h>

#include "engine/version.hpp"

TEST(EngineVersion, MatchesProjectVersionFormat) {
    const std::string v = gmdem::engine_version();
    // major.minor.patch
    EXPECT_EQ(std::count(v.begin(), v.end(), '.'), 2) << v;
}
