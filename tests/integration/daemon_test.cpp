// The real gmdemd over a socket: submit, watch, fetch result, curve, HDF5; bad input; cancel; token.
#include <hdf5.h>

#include <fstream>

#include <gtest/gtest.h>

#include "daemon_process.hpp"
#include "test_app.hpp"

using namespace gmdem::test;
using nlohmann::json;

namespace {
json small_tensile() {
    return example_job("tensile-small");
}
// The same strip pulled 100x slower: runs for a minute or more, long enough to cancel.
json slow_tensile() {
    json j = small_tensile();
    j["loading"]["numerical_speed_mm_s"] = 5;
    j["label"] = "slow";
    return j;
}
bool has_pointer(const json& problem, const std::string& pointer) {
    for (const auto& e : problem.value("errors", json::array()))
        if (e.value("pointer", "") == pointer) return true;
    return false;
}
using Fixture = DaemonFixture;
}  // namespace

TEST(Daemon, SubmitWatchResultCurveHdf5) {
    Fixture f;
    auto c = f.daemon.client();
    auto created = c.request("POST", "/v1/jobs", small_tensile().dump());
    ASSERT_EQ(created.status, 201) << created.body;
    const std::string id = created.json()["id"];
    EXPECT_EQ(created.header("location"), "/v1/jobs/" + id);

    const std::string events = c.get_stream("/v1/jobs/" + id + "/events");  // returns when the job ends
    EXPECT_NE(events.find("text/event-stream"), std::string::npos);
    EXPECT_NE(events.find("event: status"), std::string::npos);
    EXPECT_NE(events.find("\"status\":\"succeeded\""), std::string::npos) << events;

    auto job = wait_status(c, id, "succeeded,failed");
    ASSERT_EQ(job["status"], "succeeded") << job.dump();
    EXPECT_EQ(job["attempts"], 1);
    EXPECT_EQ(job["parameters"]["set"], "meidani2017-hdpe");
    EXPECT_EQ(job["parameters"]["revision"], 1);
    EXPECT_FALSE(job["engine_version"].is_null());
    EXPECT_FALSE(job["started_at"].is_null());
    EXPECT_FALSE(job["finished_at"].is_null());
    EXPECT_DOUBLE_EQ(job["progress"]["fraction"].get<double>(), 1.0);

    auto result = c.request("GET", "/v1/jobs/" + id + "/result");
    ASSERT_EQ(result.status, 200);
    EXPECT_GT(result.json()["peak_force_N"].get<double>(), 0);

    auto curve = c.request("GET", "/v1/jobs/" + id + "/curve").json();
    ASSERT_TRUE(curve["columns"].is_array());
    EXPECT_GT(curve["rows"].size(), 10u);
    auto csv = c.request("GET", "/v1/jobs/" + id + "/curve?format=csv");
    EXPECT_EQ(csv.header("content-type").rfind("text/csv", 0), 0u);
    EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'),
              static_cast<long>(curve["rows"].size()) + 1);
    auto csv2 = c.request("GET", "/v1/jobs/" + id + "/curve", "", {{"Accept", "text/csv"}});
    EXPECT_EQ(csv2.body, csv.body);

    auto artifacts = c.request("GET", "/v1/jobs/" + id + "/artifacts").json();
    bool listed = false;
    for (const auto& a : artifacts["artifacts"]) listed |= a["name"] == "result.h5";
    ASSERT_TRUE(listed) << artifacts.dump();
    auto h5 = c.request("GET", "/v1/jobs/" + id + "/artifacts/result.h5");
    ASSERT_EQ(h5.status, 200);
    EXPECT_EQ(h5.header("content-type"), "application/x-hdf5");
    EXPECT_EQ(h5.header("content-length"), std::to_string(h5.body.size()));
    const auto local = f.dir / "downloaded.h5";
    std::ofstream(local, std::ios::binary) << h5.body;
    hid_t file = H5Fopen(local.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    EXPECT_GT(H5Lexists(file, "/curve", H5P_DEFAULT), 0);
    EXPECT_GT(H5Lexists(file, "/curve/force_N", H5P_DEFAULT), 0);
    H5Fclose(file);
    EXPECT_EQ(c.request("GET", "/v1/jobs/" + id + "/artifacts/..%2Fgmdem.sqlite").status, 404);
    EXPECT_EQ(c.request("GET", "/v1/jobs/" + id + "/artifacts/nope.h5").status, 404);
}

TEST(Daemon, BadInputAnswers) {
    Fixture f({"--workers", "0"});
    auto c = f.daemon.client();
    auto r = c.request("POST", "/v1/jobs", "{\"kind\": ");
    EXPECT_EQ(r.status, 400);
    EXPECT_EQ(r.header("content-type"), "application/problem+json");
    json bad = small_tensile();
    bad["loading"]["numerical_speed_mm_s"] = 0;
    r = c.request("POST", "/v1/jobs", bad.dump());
    EXPECT_EQ(r.status, 422);
    EXPECT_TRUE(has_pointer(r.json(), "/loading/numerical_speed_mm_s")) << r.body;
    bad = small_tensile();
    bad["specimen"].erase("shape");
    r = c.request("POST", "/v1/jobs", bad.dump());
    EXPECT_EQ(r.status, 422);
    EXPECT_FALSE(r.json()["errors"].empty());
    EXPECT_EQ(c.request("GET", "/v1/nowhere").status, 404);
    EXPECT_EQ(c.request("GET", "/v1/jobs/00000000-0000-4000-8000-000000000000").status, 404);
    r = c.request("PUT", "/v1/jobs");
    EXPECT_EQ(r.status, 405);
    EXPECT_FALSE(r.header("allow").empty());
    const std::string big = c.raw(
        "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        "Content-Length: 2000000\r\n\r\n{}");
    EXPECT_EQ(big.rfind("HTTP/1.1 413", 0), 0u) << big.substr(0, 200);
    EXPECT_EQ(c.request("GET", "/v1/openapi.json").json()["openapi"], "3.1.0");
    EXPECT_NE(c.request("GET", "/metrics").body.find("gmdem_http_requests_total"), std::string::npos);
}

TEST(Daemon, CancelQueuedAndRunning) {
    Fixture f;
    auto c = f.daemon.client();
    const std::string running = c.request("POST", "/v1/jobs", slow_tensile().dump()).json()["id"];
    ASSERT_EQ(wait_status(c, running, "running", std::chrono::seconds(30))["status"], "running");
    const std::string queued = c.request("POST", "/v1/jobs", slow_tensile().dump()).json()["id"];
    auto r = c.request("POST", "/v1/jobs/" + queued + ":cancel");
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.json()["status"], "cancelled");
    EXPECT_EQ(c.request("POST", "/v1/jobs/" + queued + ":cancel").status, 409);

    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let it do some work
    const auto t0 = std::chrono::steady_clock::now();
    r = c.request("POST", "/v1/jobs/" + running + ":cancel");
    EXPECT_EQ(r.status, 202) << r.body;
    auto job = wait_status(c, running, "cancelled,succeeded,failed", std::chrono::seconds(10));
    EXPECT_EQ(job["status"], "cancelled");
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(2000));
    std::this_thread::sleep_for(
        std::chrono::milliseconds(700));  // the worker is free: the queued one must not start
    auto q = c.request("GET", "/v1/jobs/" + queued).json();
    EXPECT_EQ(q["status"], "cancelled");
    EXPECT_TRUE(q["started_at"].is_null());
    EXPECT_EQ(q["attempts"], 0);
}

TEST(Daemon, IdempotencyAndPagination) {
    Fixture f({"--workers", "0"});
    auto c = f.daemon.client();
    const std::string body = small_tensile().dump();
    auto a = c.request("POST", "/v1/jobs", body, {{"Idempotency-Key", "abc"}});
    auto b = c.request("POST", "/v1/jobs", body, {{"Idempotency-Key", "abc"}});
    EXPECT_EQ(a.status, 201);
    EXPECT_EQ(b.status, 200);
    EXPECT_EQ(a.json()["id"], b.json()["id"]);
    json other = small_tensile();
    other["priority"] = 3;
    EXPECT_EQ(c.request("POST", "/v1/jobs", other.dump(), {{"Idempotency-Key", "abc"}}).status, 422);
    for (int i = 0; i < 6; ++i) c.request("POST", "/v1/jobs", body);
    std::set<std::string> ids;
    std::string token;
    int pages = 0;
    do {
        auto page =
            c.request("GET", "/v1/jobs?page_size=3" + (token.empty() ? "" : "&page_token=" + token)).json();
        for (const auto& j : page["jobs"]) ids.insert(j["id"].get<std::string>());
        token = page["next_page_token"].is_null() ? "" : page["next_page_token"].get<std::string>();
    } while (!token.empty() && ++pages < 10);
    EXPECT_EQ(ids.size(), 7u);
    EXPECT_EQ(c.request("GET", "/v1/jobs?status=queued&kind=tensile&page_size=100").json()["jobs"].size(),
              7u);
}

TEST(Daemon, TokenProtected) {
    auto dir = temp_dir("gmdem-token");
    std::ofstream(dir / "token") << "t0ken-value\n";
    Fixture f({"--workers", "0", "--token-file", (dir / "token").string()});
    EXPECT_EQ(f.daemon.client().request("GET", "/v1/health").status, 200);
    EXPECT_EQ(f.daemon.client().request("GET", "/v1/jobs").status, 401);
    EXPECT_EQ(f.daemon.client("wrong").request("GET", "/v1/jobs").status, 401);
    EXPECT_EQ(f.daemon.client("wrong").request("POST", "/v1/jobs", small_tensile().dump()).status, 401);
    EXPECT_EQ(f.daemon.client("t0ken-value").request("GET", "/v1/jobs").status, 200);
    std::filesystem::remove_all(dir);
}
