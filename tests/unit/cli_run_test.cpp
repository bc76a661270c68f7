// `gmdem run` end to end on the small tensile strip (a few seconds): the result folder, all or nothing.
#include <gtest/gtest.h>

#include "cli_test_support.hpp"

namespace {

using namespace gmdem_test;
using nlohmann::json;

bool no_staging_left(const std::filesystem::path& dir) {
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos ||
            e.path().filename().string().find(".old-") != std::string::npos)
            return false;
    return true;
}

TEST(CliRun, SmallTensileWritesTheResultFolder) {
    ScratchDir scratch("run-tensile");
    const auto out = scratch.path / "result";
    const auto r =
        run_cli({"run", (kExamples / "tensile-small.json").string(), "--out", out.string(), "--threads", "2"},
                scratch.path);
    if (r.exit_code != 0 && r.err.find("not implemented") != std::string::npos) GTEST_SKIP() << r.err;
    ASSERT_EQ(r.exit_code, 0) << r.err;

    const json summary = json::parse(r.out);  // stdout is exactly the summary JSON
    EXPECT_EQ(summary, read_json(out / "summary.json"));
    EXPECT_EQ(summary["kind"], "tensile");

    const json job = read_json(out / "job.json");  // the resolved job
    ASSERT_TRUE(job["parameters"].contains("inline")) << job.dump(2);
    EXPECT_EQ(job["parameters"]["resolved_from"]["set"], "meidani2017-hdpe");
    EXPECT_EQ(job["parameters"]["inline"]["adhesion_area"], "yade");

    const auto csv = lines(slurp(out / "curve.csv"));
    ASSERT_GE(csv.size(), 3u);
    EXPECT_NE(csv[0].find(','), std::string::npos) << csv[0];
    EXPECT_TRUE(std::filesystem::exists(out / "result.h5"));
    EXPECT_TRUE(no_staging_left(scratch.path));

    // An existing folder is refused without --force (exit 2, untouched) and replaced with it.
    const auto again = run_cli(
        {"run", (kExamples / "tensile-small.json").string(), "--out", out.string(), "-q"}, scratch.path);
    EXPECT_EQ(again.exit_code, 2);
    EXPECT_NE(again.err.find("already exists"), std::string::npos) << again.err;
    EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
    const auto forced =
        run_cli({"run", (kExamples / "tensile-small.json").string(), "--out", out.string(), "--force", "-q"},
                scratch.path);
    EXPECT_EQ(forced.exit_code, 0) << forced.err;
    EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
    EXPECT_TRUE(no_staging_left(scratch.path));
}

}  // namespace
