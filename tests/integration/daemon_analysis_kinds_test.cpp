// The sweep and calibration kinds through the real gmdemd: a sweep's table has one row per child; a
// calibration stores its parameter set as a new revision that later jobs can name, and each of its runs is a
// child job.
#include <gtest/gtest.h>

#include <csignal>

#include "daemon_process.hpp"
#include "test_app.hpp"

using namespace gmdem::test;
using nlohmann::json;

namespace {
struct Fixture : DaemonFixture {
    Fixture() : DaemonFixture({"--workers", "1"}, "gmdem-analysis-kinds") {}
};
}  // namespace

TEST(DaemonAnalysisKinds, SweepTableHasOneRowPerChild) {
    Fixture f;
    auto c = f.daemon.client();
    auto created = c.request("POST", "/v1/jobs", example_job("sweep-small").dump());
    ASSERT_EQ(created.status, 201) << created.body;
    auto job = wait_status(c, created.json()["id"], "succeeded,failed", std::chrono::seconds(240));
    ASSERT_EQ(job["status"], "succeeded") << job.dump();
    auto table = c.request("GET", "/v1/jobs/" + job["id"].get<std::string>() + "/curve").json();
    ASSERT_EQ(table["rows"].size(), 3u) << table.dump();
    // Figure 6's trend: the secant modulus grows with E_i (1.5, 3, 4.5 GPa).
    const auto& cols = table["columns"];
    std::size_t k = 0;
    while (k < cols.size() && cols[k] != "secant_modulus_MPa") ++k;
    ASSERT_LT(k, cols.size());
    EXPECT_LT(table["rows"][0][k].get<double>(), table["rows"][1][k].get<double>());
    EXPECT_LT(table["rows"][1][k].get<double>(), table["rows"][2][k].get<double>());
}

TEST(DaemonAnalysisKinds, CalibrationStoresANewParameterSetRevision) {
    Fixture f;
    auto c = f.daemon.client();
    const json cal = example_job("calibration-small");
    auto created = c.request("POST", "/v1/jobs", cal.dump());
    ASSERT_EQ(created.status, 201) << created.body;
    auto job = wait_status(c, created.json()["id"], "succeeded,failed", std::chrono::seconds(240));
    ASSERT_EQ(job["status"], "succeeded") << job.dump();
    auto result = c.request("GET", "/v1/jobs/" + job["id"].get<std::string>() + "/result").json();
    ASSERT_TRUE(result.contains("stored_parameter_set")) << result.dump();
    const std::string name = result["stored_parameter_set"]["name"];
    auto set = c.request("GET", "/v1/parameter-sets/" + name);
    ASSERT_EQ(set.status, 200) << set.body;
    EXPECT_EQ(set.json()["revision"], result["stored_parameter_set"]["revision"]);
    EXPECT_EQ(set.json()["parameters"]["particle_modulus_Pa"],
              result["parameter_set"]["parameters"]["particle_modulus_Pa"]);
    // Every run of the calibration is an ordinary child job, named in the provenance.
    const std::string id = job["id"];
    const json kids = c.request("GET", "/v1/jobs?parent_id=" + id + "&page_size=100").json()["jobs"];
    const json& runs = result["provenance"]["children"];
    ASSERT_GE(runs.size(), 2u);
    EXPECT_EQ(kids.size(), runs.size()) << kids.dump();
    for (const auto& run : runs) {
        ASSERT_TRUE(run.contains("job_id")) << run.dump();
        const json kid = c.request("GET", "/v1/jobs/" + run["job_id"].get<std::string>()).json();
        EXPECT_EQ(kid["parent_id"], id);
        EXPECT_EQ(kid["status"], "succeeded");
        EXPECT_EQ(kid["summary"]["peak_force_N"], run["summary"]["peak_force_N"]);
    }
}
