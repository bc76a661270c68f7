// The SQLite store: migrations, claim order, crash recovery, parameter-set revisions.
#include <gtest/gtest.h>

#include "server/store/migrations.hpp"
#include "server/store/sqlite.hpp"
#include "test_app.hpp"

using namespace gmdem::server;

namespace {
NewJob job(int priority, const std::string& label) {
    NewJob j;
    j.kind = "tensile";
    j.label = label;
    j.priority = priority;
    j.job = {{"kind", "tensile"}, {"label", label}};
    j.resolved_parameters = {{"density_kg_m3", 940}};
    return j;
}
}  // namespace

TEST(Store, MigratesOnceAndRecordsVersion) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    { Store a(dir / "db.sqlite"); }
    { Store b(dir / "db.sqlite"); }  // a second open applies nothing
    sql::Connection db(dir / "db.sqlite");
    sql::Statement st(db, "PRAGMA user_version");
    st.step();
    EXPECT_EQ(st.integer(0), schema_version_latest());
    sql::Statement mode(db, "PRAGMA journal_mode");
    mode.step();
    EXPECT_EQ(mode.text(0), "wal");
    std::filesystem::remove_all(dir);
}

TEST(Store, ClaimsByPriorityThenFifo) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    const auto low1 = store.insert_job(job(0, "low1")).job.id;
    const auto high = store.insert_job(job(5, "high")).job.id;
    const auto low2 = store.insert_job(job(0, "low2")).job.id;
    EXPECT_EQ(store.claim_next("v")->id, high);
    auto second = store.claim_next("v");
    EXPECT_EQ(second->id, low1);
    EXPECT_EQ(second->status, "running");
    EXPECT_EQ(second->attempts, 1);
    EXPECT_EQ(store.claim_next("v")->id, low2);
    EXPECT_FALSE(store.claim_next("v"));
    std::filesystem::remove_all(dir);
}

TEST(Store, RecoveryRequeuesOrFails) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    NewJob once = job(0, "once");
    once.max_attempts = 1;
    const auto a = store.insert_job(job(1, "retry")).job.id;
    const auto b = store.insert_job(once).job.id;
    store.claim_next("v");
    store.claim_next("v");
    EXPECT_EQ(store.recover_interrupted_jobs(), 2);
    EXPECT_EQ(store.get_job(a)->status, "queued");
    EXPECT_EQ(store.get_job(a)->attempts, 1);
    auto failed = store.get_job(b);
    EXPECT_EQ(failed->status, "failed");
    EXPECT_EQ(failed->problem["detail"], "the daemon stopped while the job ran, 1 attempts used");
    // requeue after shutdown gives the attempt back
    auto again = store.claim_next("v");
    EXPECT_EQ(again->attempts, 2);
    store.requeue_interrupted(again->id);
    EXPECT_EQ(store.get_job(a)->attempts, 1);
    EXPECT_EQ(store.get_job(a)->status, "queued");
    std::filesystem::remove_all(dir);
}

TEST(Store, ParameterSetRevisionsAreImmutable) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    EXPECT_TRUE(store.seed_parameter_set("p", "", {{"x", 1}}));
    EXPECT_FALSE(store.seed_parameter_set("p", "", {{"x", 9}}));
    EXPECT_EQ(store.put_parameter_set("p", "second", {{"x", 2}}).revision, 2);
    EXPECT_EQ(store.get_parameter_set("p", 1)->parameters["x"], 1);
    EXPECT_EQ(store.get_parameter_set("p")->parameters["x"], 2);
    EXPECT_EQ(store.list_parameter_sets().size(), 1u);
    std::filesystem::remove_all(dir);
}

TEST(Store, CancelAskedBeforeACrashIsHonouredAtRestart) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    const auto id = store.insert_job(job(0, "x")).job.id;
    store.claim_next("v");
    EXPECT_EQ(store.request_cancel(id), CancelOutcome::RequestedRunning);
    store.recover_interrupted_jobs();
    EXPECT_EQ(store.get_job(id)->status, "cancelled");
    EXPECT_FALSE(store.claim_next("v"));
    std::filesystem::remove_all(dir);
}
