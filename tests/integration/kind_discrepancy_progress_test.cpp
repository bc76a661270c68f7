// The discrepancy kind says what it is doing before each DEM run starts, not only after it ends: a run of
// the full specimen can take minutes, and a job must not sit at progress 0 with no message meanwhile.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/jobs/job_kind.hpp"
#include "tests/synthetic/discrepancy_fixture.hpp"
#include "tests/synthetic/synthetic_hdpe.hpp"

TEST(DiscrepancyKindProgress, EachRunIsAnnouncedWithItsPhaseBeforeItStarts) {
    gmdem::server::KindRegistry kinds;
    gmdem::server::register_builtin_kinds(kinds);
    const gmdem::server::JobKind* kind = kinds.find("discrepancy");
    ASSERT_NE(kind, nullptr);
    const auto dataset =
        gmdem::testing::synthetic_dataset(gmdem::testing::SyntheticHdpe{}, {{50, 23, "MD", 3}});
    std::vector<std::string> messages;
    gmdem::server::RunContext ctx;
    ctx.threads = 1;
    ctx.on_progress = [&](const gmdem::io::Progress& p) { messages.push_back(p.message); };
    kind->run(gmdem::testing::discrepancy_job(dataset), ctx);
    ASSERT_FALSE(messages.empty());
    // The first word comes before the first run has ended: the calibration's first run, running.
    EXPECT_EQ(messages.front().rfind("calibration: ", 0), 0u) << messages.front();
    EXPECT_NE(messages.front().find("(run 1 running, 0 done)"), std::string::npos) << messages.front();
    // One message as each run starts, counting up, each with the runs done before it.
    ASSERT_GT(messages.size(), 2u);
    for (std::size_t i = 0; i < messages.size(); ++i) {
        EXPECT_NE(messages[i].find("(run " + std::to_string(i + 1) + " running, "), std::string::npos)
            << messages[i];
    }
    EXPECT_EQ(messages.back().find(" running, 0 done)"), std::string::npos)
        << "the runs done are counted: " << messages.back();
}
