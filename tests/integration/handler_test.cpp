// The pure request handler, route by route, without sockets.
#include <gtest/gtest.h>

#include "test_app.hpp"

using gmdem::test::TestApp;
using nlohmann::json;

namespace {
json small_tensile() {
    return gmdem::test::example_job("tensile-small");
}

std::string submit(TestApp& app, json job = small_tensile()) {
    auto r = app.call("POST", "/v1/jobs", job.dump());
    EXPECT_EQ(r.status, 201) << r.body;
    return json::parse(r.body).at("id").get<std::string>();
}

bool has_pointer(const std::string& body, const std::string& pointer) {
    const json doc = json::parse(body);
    for (const auto& e : doc.at("errors"))
        if (e.at("pointer") == pointer) return true;
    return false;
}
}  // namespace

TEST(Handler, HealthAndRouting) {
    TestApp app;
    EXPECT_EQ(app.call("GET", "/v1/health").status, 200);
    auto r = app.call("GET", "/v1/nothing");
    EXPECT_EQ(r.status, 404);
    EXPECT_EQ(r.content_type, "application/problem+json");
    r = app.call("DELETE", "/v1/jobs");
    EXPECT_EQ(r.status, 405);
    EXPECT_NE(r.header("Allow").find("POST"), std::string::npos);
    EXPECT_NE(r.header("Allow").find("GET"), std::string::npos);
    EXPECT_EQ(app.call("GET", "/v1/openapi.json").status, 200);
    EXPECT_EQ(app.call("GET", "/v1/job.schema.json").status, 200);
    EXPECT_EQ(app.call("GET", "/v1/nope.schema.json").status, 404);
    EXPECT_EQ(app.call("GET", "/v1/jobs/x:cancel").status, 405);
}

TEST(Handler, SubmitGetList) {
    TestApp app;
    auto r = app.call("POST", "/v1/jobs", small_tensile().dump());
    ASSERT_EQ(r.status, 201) << r.body;
    auto job = json::parse(r.body);
    EXPECT_EQ(r.header("Location"), "/v1/jobs/" + job["id"].get<std::string>());
    EXPECT_EQ(job["status"], "queued");
    EXPECT_EQ(job["parameters"]["set"], "meidani2017-hdpe");
    EXPECT_EQ(job["parameters"]["revision"], 1);
    EXPECT_DOUBLE_EQ(job["parameters"]["resolved"]["normal_cohesion_Pa"].get<double>(), 1e9);
    auto got = app.call_json("GET", "/v1/jobs/" + job["id"].get<std::string>());
    EXPECT_EQ(got["id"], job["id"]);
    EXPECT_EQ(got["kind"], "tensile");
    EXPECT_EQ(app.call("GET", "/v1/jobs/00000000-0000-4000-8000-000000000000").status, 404);
    EXPECT_EQ(app.call("GET", "/v1/jobs/..%2f..%2fetc").status, 404);
    auto list = app.call_json("GET", "/v1/jobs?status=queued&kind=tensile");
    EXPECT_EQ(list["jobs"].size(), 1u);
    EXPECT_EQ(app.call_json("GET", "/v1/jobs?status=running")["jobs"].size(), 0u);
    EXPECT_EQ(app.call("GET", "/v1/jobs?status=bogus").status, 400);
}

TEST(Handler, OverridesAndInlineParameters) {
    TestApp app;
    json job = small_tensile();
    job["parameters"] = {
        {"set", "meidani2017-hdpe"}, {"revision", 1}, {"overrides", {{"normal_cohesion_Pa", 2e9}}}};
    auto r = app.call("POST", "/v1/jobs", job.dump());
    ASSERT_EQ(r.status, 201) << r.body;
    EXPECT_DOUBLE_EQ(json::parse(r.body)["parameters"]["resolved"]["normal_cohesion_Pa"].get<double>(), 2e9);
    job["parameters"] = {
        {"inline", app.call_json("GET", "/v1/parameter-sets/meidani2017-hdpe")["parameters"]}};
    r = app.call("POST", "/v1/jobs", job.dump());
    ASSERT_EQ(r.status, 201) << r.body;
    EXPECT_TRUE(json::parse(r.body)["parameters"]["set"].is_null());
    job["parameters"] = {{"set", "meidani2017-hdpe"}, {"revision", 7}};
    r = app.call("POST", "/v1/jobs", job.dump());
    EXPECT_EQ(r.status, 422);
    EXPECT_TRUE(has_pointer(r.body, "/parameters/revision")) << r.body;
}

TEST(Handler, BadInput) {
    TestApp app;
    auto r = app.call("POST", "/v1/jobs", "{not json");
    EXPECT_EQ(r.status, 400);
    EXPECT_EQ(json::parse(r.body)["type"], "urn:gmdem:problem:malformed-json");

    json job = small_tensile();
    job["specimen"]["sphere_diameter_mm"] = -1;
    r = app.call("POST", "/v1/jobs", job.dump());
    EXPECT_EQ(r.status, 422);
    EXPECT_TRUE(has_pointer(r.body, "/specimen/sphere_diameter_mm")) << r.body;

    job = small_tensile();
    job["specimen"]["colour"] = "red";
    r = app.call("POST", "/v1/jobs", job.dump());
    EXPECT_EQ(r.status, 422);
    EXPECT_FALSE(json::parse(r.body)["errors"].empty()) << r.body;

    job = small_tensile();
    job["kind"] = "origami";
    r = app.call("POST", "/v1/jobs", job.dump());
    EXPECT_EQ(r.status, 422);
    EXPECT_TRUE(has_pointer(r.body, "/kind")) << r.body;

    job = small_tensile();
    job["parameters"] = "no-such-set";
    r = app.call("POST", "/v1/jobs", job.dump());
    EXPECT_EQ(r.status, 422);
    EXPECT_TRUE(has_pointer(r.body, "/parameters")) << r.body;

    r = app.call("POST", "/v1/jobs", std::string((1 << 20) + 1, ' '));
    EXPECT_EQ(r.status, 413);
}

TEST(Handler, Idempotency) {
    TestApp app;
    const std::string body = small_tensile().dump();
    auto a = app.call("POST", "/v1/jobs", body, {{"idempotency-key", "k-1"}});
    ASSERT_EQ(a.status, 201);
    auto b = app.call("POST", "/v1/jobs", body, {{"idempotency-key", "k-1"}});
    EXPECT_EQ(b.status, 200);
    EXPECT_EQ(json::parse(a.body)["id"], json::parse(b.body)["id"]);
    json other = small_tensile();
    other["label"] = "different";
    auto c = app.call("POST", "/v1/jobs", other.dump(), {{"idempotency-key", "k-1"}});
    EXPECT_EQ(c.status, 422);
    EXPECT_EQ(app.call_json("GET", "/v1/jobs")["jobs"].size(), 1u);
}

TEST(Handler, Pagination) {
    TestApp app;
    for (int i = 0; i < 5; ++i) submit(app);
    std::set<std::string> seen;
    std::string token;
    int pages = 0;
    do {
        auto page =
            app.call_json("GET", "/v1/jobs?page_size=2" + (token.empty() ? "" : "&page_token=" + token));
        for (const auto& j : page["jobs"]) seen.insert(j["id"].get<std::string>());
        token = page["next_page_token"].is_null() ? "" : page["next_page_token"].get<std::string>();
        ++pages;
    } while (!token.empty() && pages < 10);
    EXPECT_EQ(seen.size(), 5u);
    EXPECT_EQ(pages, 3);
    EXPECT_EQ(app.call("GET", "/v1/jobs?page_token=garbage").status, 400);
    EXPECT_EQ(app.call("GET", "/v1/jobs?page_size=0").status, 400);
}

TEST(Handler, CancelQueued) {
    TestApp app;
    const auto id = submit(app);
    auto r = app.call("POST", "/v1/jobs/" + id + ":cancel");
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(json::parse(r.body)["status"], "cancelled");
    EXPECT_EQ(app.call("POST", "/v1/jobs/" + id + ":cancel").status, 409);
    EXPECT_EQ(app.call("POST", "/v1/jobs/00000000-0000-4000-8000-000000000000:cancel").status, 404);
    EXPECT_FALSE(app.lifecycle().claim().has_value());  // a cancelled job never starts
}

TEST(Handler, RunResultCurveArtifactsEvents) {
    TestApp app;
    const auto id = submit(app);
    EXPECT_EQ(app.call("GET", "/v1/jobs/" + id + "/result").status, 409);
    auto lifecycle = app.lifecycle();
    auto job = lifecycle.claim();
    ASSERT_TRUE(job);
    std::atomic<bool> cancel{false}, stopping{false};
    lifecycle.run_claimed_job(*job, cancel, stopping);

    auto got = app.call_json("GET", "/v1/jobs/" + id);
    EXPECT_EQ(got["status"], "succeeded");
    EXPECT_EQ(got["attempts"], 1);
    EXPECT_FALSE(got["engine_version"].is_null());
    EXPECT_DOUBLE_EQ(app.call_json("GET", "/v1/jobs/" + id + "/result")["peak_force_N"].get<double>(), 12.5);
    auto curve = app.call_json("GET", "/v1/jobs/" + id + "/curve");
    EXPECT_EQ(curve["columns"][1], "force_N");
    auto csv = app.call("GET", "/v1/jobs/" + id + "/curve?format=csv");
    EXPECT_EQ(csv.content_type.rfind("text/csv", 0), 0u);
    EXPECT_EQ(csv.body.substr(0, 16), "\"strain\",\"force_");
    EXPECT_EQ(app.call("GET", "/v1/jobs/" + id + "/curve", "", {{"accept", "text/csv"}})
                  .content_type.rfind("text/csv", 0),
              0u);

    auto arts = app.call_json("GET", "/v1/jobs/" + id + "/artifacts");
    ASSERT_EQ(arts["artifacts"].size(), 1u);
    EXPECT_EQ(arts["artifacts"][0]["name"], "result.h5");
    auto file = app.call("GET", "/v1/jobs/" + id + "/artifacts/result.h5");
    EXPECT_EQ(file.status, 200);
    ASSERT_TRUE(file.file);
    EXPECT_EQ(file.content_type, "application/x-hdf5");
    EXPECT_EQ(app.call("GET", "/v1/jobs/" + id + "/artifacts/..").status, 404);
    EXPECT_EQ(app.call("GET", "/v1/jobs/" + id + "/artifacts/..%2f..%2fgmdem.sqlite").status, 404);
    EXPECT_EQ(app.call("GET", "/v1/jobs/" + id + "/artifacts/missing.h5").status, 404);
    EXPECT_EQ(app.call("POST", "/v1/jobs/" + id + ":cancel").status, 409);

    auto events = app.call("GET", "/v1/jobs/" + id + "/events");
    ASSERT_TRUE(events.events);
    auto chunk = events.events->poll();
    EXPECT_TRUE(chunk.done);
    EXPECT_NE(chunk.text.find("event: progress"), std::string::npos) << chunk.text;
    EXPECT_NE(chunk.text.find("\"status\":\"succeeded\""), std::string::npos) << chunk.text;

    auto metrics = app.call("GET", "/metrics");
    EXPECT_NE(metrics.body.find("gmdem_jobs{status=\"succeeded\",kind=\"tensile\"} 1"), std::string::npos)
        << metrics.body;
    EXPECT_NE(metrics.body.find("gmdem_http_requests_total{route=\"/v1/jobs/{id}\",code=\"200\"}"),
              std::string::npos);
    EXPECT_NE(metrics.body.find("gmdem_job_duration_seconds_count{kind=\"tensile\"} 1"), std::string::npos);
    EXPECT_NE(metrics.body.find("gmdem_queue_depth 0"), std::string::npos);
}

TEST(Handler, FailingJobsFailAlone) {
    TestApp app;
    app.kinds.add({"tensile", "job-tensile", "throws",
                   [](const json&, const gmdem::server::RunContext&) -> gmdem::server::RunOutcome {
                       throw gmdem::io::JobError("step 12: the time step is unstable");
                   }});
    app.kinds.add({"puncture", "job-puncture", "oom",
                   [](const json&, const gmdem::server::RunContext&) -> gmdem::server::RunOutcome {
                       throw std::bad_alloc();
                   }});
    const auto a = submit(app);
    const auto b = submit(app, gmdem::test::example_job("puncture-small"));
    auto lifecycle = app.lifecycle();
    std::atomic<bool> cancel{false}, stopping{false};
    for (int i = 0; i < 2; ++i) lifecycle.run_claimed_job(*lifecycle.claim(), cancel, stopping);
    auto ja = app.call_json("GET", "/v1/jobs/" + a);
    EXPECT_EQ(ja["status"], "failed");
    EXPECT_EQ(ja["problem"]["detail"], "step 12: the time step is unstable");
    auto jb = app.call_json("GET", "/v1/jobs/" + b);
    EXPECT_EQ(jb["status"], "failed");
    EXPECT_EQ(jb["problem"]["type"], "urn:gmdem:problem:out-of-memory");
    EXPECT_EQ(app.call("GET", "/v1/jobs/" + a + "/result").status, 409);
}

TEST(Handler, ParameterSets) {
    TestApp app;
    auto list = app.call_json("GET", "/v1/parameter-sets");
    ASSERT_EQ(list["parameter_sets"].size(), 1u);
    json set = {{"name", "stiffer"},
                {"description", "test"},
                {"parameters", list["parameter_sets"][0]["parameters"]}};
    auto r = app.call("POST", "/v1/parameter-sets", set.dump());
    ASSERT_EQ(r.status, 201) << r.body;
    EXPECT_EQ(json::parse(r.body)["revision"], 1);
    set["parameters"]["particle_modulus_Pa"] = 4e9;
    r = app.call("POST", "/v1/parameter-sets", set.dump());
    EXPECT_EQ(json::parse(r.body)["revision"], 2);
    EXPECT_EQ(r.header("Location"), "/v1/parameter-sets/stiffer?revision=2");
    EXPECT_DOUBLE_EQ(
        app.call_json("GET", "/v1/parameter-sets/stiffer")["parameters"]["particle_modulus_Pa"].get<double>(),
        4e9);
    EXPECT_DOUBLE_EQ(
        app.call_json("GET", "/v1/parameter-sets/stiffer?revision=1")["parameters"]["particle_modulus_Pa"]
            .get<double>(),
        3e9);
    EXPECT_EQ(app.call("GET", "/v1/parameter-sets/stiffer?revision=3").status, 404);
    EXPECT_EQ(app.call("GET", "/v1/parameter-sets/nope").status, 404);
    set["name"] = "Bad Name";
    r = app.call("POST", "/v1/parameter-sets", set.dump());
    EXPECT_EQ(r.status, 422);
    EXPECT_TRUE(has_pointer(r.body, "/name")) << r.body;
    EXPECT_EQ(app.call_json("GET", "/v1/parameter-sets")["parameter_sets"].size(), 2u);
}

TEST(Handler, BearerToken) {
    TestApp app;
    app.context.token = "s3cret-token";
    EXPECT_EQ(app.call("GET", "/v1/health").status, 200);
    auto r = app.call("GET", "/v1/jobs");
    EXPECT_EQ(r.status, 401);
    EXPECT_FALSE(r.header("WWW-Authenticate").empty());
    EXPECT_EQ(app.call("GET", "/v1/jobs", "", {{"authorization", "Bearer wrong"}}).status, 401);
    EXPECT_EQ(app.call("GET", "/v1/jobs", "", {{"authorization", "Bearer s3cret-token"}}).status, 200);
}
