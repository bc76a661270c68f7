// The SQLite store: migrations, claim order, crash recovery, parameter-set revisions, progress, event
// wake-ups.
#include <atomic>
#include <chrono>
#include <map>
#include <thread>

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

TEST(Store, RecoveryRequeuesWithoutUsingAnAttempt) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    NewJob once = job(0, "once");
    once.max_attempts = 1;
    const auto a = store.insert_job(job(1, "retry")).job.id;
    const auto b = store.insert_job(once).job.id;
    store.claim_next("v");
    store.claim_next("v");
    EXPECT_EQ(store.recover_interrupted_jobs(), 2);
    // A crash is not the job's fault: both go back, even the one allowed a single attempt.
    for (const auto& id : {a, b}) {
        const auto j = store.get_job(id);
        EXPECT_EQ(j->status, "queued");
        EXPECT_EQ(j->attempts, 0);
        EXPECT_EQ(j->interruptions, 1);
    }
    // requeue after shutdown gives the attempt back and is no interruption
    auto again = store.claim_next("v");
    EXPECT_EQ(again->attempts, 1);
    store.requeue_interrupted(again->id);
    EXPECT_EQ(store.get_job(again->id)->attempts, 0);
    EXPECT_EQ(store.get_job(again->id)->interruptions, 1);
    EXPECT_EQ(store.get_job(again->id)->status, "queued");
    std::filesystem::remove_all(dir);
}

TEST(Store, CrashesCloseTogetherNeitherUseAttemptsNorHitTheSameJobs) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    std::vector<std::string> ids;
    for (int i = 0; i < 40; ++i) ids.push_back(store.insert_job(job(0, "j" + std::to_string(i))).job.id);
    // Twenty crashes, each while two workers run a job: a crash right after each claim.
    std::map<std::string, int> times_interrupted;
    for (int crash = 0; crash < 20; ++crash) {
        for (int w = 0; w < 2; ++w) {
            auto claimed = store.claim_next("v");
            ASSERT_TRUE(claimed);
            ++times_interrupted[claimed->id];
        }
        EXPECT_EQ(store.recover_interrupted_jobs(), 2);
    }
    // The interrupted jobs waited behind the others: forty different jobs took the twenty crashes.
    EXPECT_EQ(times_interrupted.size(), 40u);
    for (const auto& id : ids) {
        const auto j = store.get_job(id);
        EXPECT_EQ(j->status, "queued") << j->problem.dump();
        EXPECT_EQ(j->attempts, 0);
    }
    // And the first of them comes round again only after every job queued before the restarts.
    EXPECT_EQ(store.claim_next("v")->id, ids[0]);
    std::filesystem::remove_all(dir);
}

TEST(Store, AJobThatIsRunningAtEveryCrashFailsAfterTenInterruptions) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    const auto id = store.insert_job(job(0, "poison")).job.id;
    for (int i = 1; i < Store::kMaxInterruptions; ++i) {
        ASSERT_EQ(store.claim_next("v")->id, id);
        store.recover_interrupted_jobs();
        ASSERT_EQ(store.get_job(id)->status, "queued") << "after " << i << " interruptions";
    }
    ASSERT_EQ(store.claim_next("v")->id, id);
    store.recover_interrupted_jobs();
    const auto j = store.get_job(id);
    EXPECT_EQ(j->status, "failed");
    EXPECT_EQ(j->interruptions, Store::kMaxInterruptions);
    EXPECT_EQ(
        j->problem["detail"],
        "the daemon stopped 10 times while this job ran; a job that brings the daemon down each time it "
        "runs is not run again");
    std::filesystem::remove_all(dir);
}

TEST(Store, RecoveryRetriedLaterTouchesOnlyTheJobsRunningAtStartUp) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    const auto old_run = store.insert_job(job(0, "old")).job.id;
    store.claim_next("v");
    const std::vector<std::string> at_start = store.running_job_ids();
    ASSERT_EQ(at_start, std::vector<std::string>{old_run});
    const auto new_run = store.insert_job(job(0, "new")).job.id;
    ASSERT_EQ(store.claim_next("v")->id, new_run);  // started by this daemon meanwhile
    EXPECT_EQ(store.recover_interrupted_jobs(&at_start), 1);
    EXPECT_EQ(store.get_job(old_run)->status, "queued");
    EXPECT_EQ(store.get_job(new_run)->status, "running");
    std::filesystem::remove_all(dir);
}

TEST(Store, ProgressCarriesAnEstimateOfTimeLeft) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    const auto id = store.insert_job(job(0, "x")).job.id;
    store.claim_next("v");
    store.update_progress(id, 0.25, 100, "early");
    EXPECT_LT(store.get_job(id)->progress_eta_s, 0);  // under a second in: not known yet
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    store.update_progress(id, 0.25, 200, "a quarter");
    const double eta = store.get_job(id)->progress_eta_s;
    EXPECT_GT(eta, 3 * 1.0);  // a quarter took >= 1.1 s: three quarters take about 3.3 s more
    EXPECT_LT(eta, 3 * 3.0);
    const auto events = store.events_after(id, 0);
    ASSERT_FALSE(events.empty());
    EXPECT_TRUE(events.back().data.contains("eta_s")) << events.back().data.dump();
    EXPECT_NEAR(events.back().data["eta_s"].get<double>(), eta, 1e-9);
    std::filesystem::remove_all(dir);
}

TEST(Store, AnAppendedEventWakesItsWatchersAndNoOthers) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    const auto a = store.insert_job(job(0, "a")).job.id;
    const auto b = store.insert_job(job(0, "b")).job.id;
    std::atomic<int> woken_a{0}, woken_b{0};
    auto watch_a = store.watch_events(a, [&] { ++woken_a; });
    auto watch_b = store.watch_events(b, [&] { ++woken_b; });
    store.append_event(a, "progress", {{"fraction", 0.1}});
    EXPECT_EQ(woken_a, 1);
    EXPECT_EQ(woken_b, 0);
    watch_a.reset();  // unsubscribed: never called again
    store.append_event(a, "progress", {{"fraction", 0.2}});
    EXPECT_EQ(woken_a, 1);
    std::filesystem::remove_all(dir);
}

TEST(Store, AnEventAppendedByAnotherProcessWakesWatchersWithinTheFallbackPoll) {
    auto dir = gmdem::test::temp_dir("gmdem-store");
    Store store(dir / "db.sqlite");
    const auto id = store.insert_job(job(0, "a")).job.id;
    std::atomic<int> woken{0};
    auto watch = store.watch_events(id, [&] { ++woken; });
    std::this_thread::sleep_for(Store::kEventFallbackPoll + std::chrono::milliseconds(500));
    const int before = woken;  // the first poll may wake once: it had not read the job's events yet
    {
        Store other(dir / "db.sqlite");  // another connection stands for another process
        other.append_event(id, "progress", {{"fraction", 0.5}});
    }
    const auto end =
        std::chrono::steady_clock::now() + 2 * Store::kEventFallbackPoll + std::chrono::seconds(1);
    while (woken == before && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_GT(woken, before);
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
