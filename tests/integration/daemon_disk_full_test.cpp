// gmdemd on a full disk (a small tmpfs; the test needs the right to mount one and is skipped without it):
// writes answer 507 problem+json, reads keep working, a restart on the full disk starts, and once space is
// freed it writes again and recovers the jobs a crash left running. Artifacts being written are never listed.
#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "daemon_process.hpp"
#include "test_app.hpp"

using namespace gmdem::test;
using nlohmann::json;

namespace {

// A tmpfs of the given size mounted on a fresh folder for one test.
class SmallDisk {
  public:
    explicit SmallDisk(const std::string& size) : dir_(temp_dir("gmdem-small-disk")) {
        mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
        if (!mounted_) why_ = std::strerror(errno);
    }
    ~SmallDisk() {
        if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
        std::error_code ec;
        std::filesystem::remove_all(dir_, ec);
    }
    bool mounted() const { return mounted_; }
    const std::string& why() const { return why_; }
    const std::filesystem::path& dir() const { return dir_; }
    // Writes a filler file until the disk has no byte left.
    void fill() {
        std::FILE* f = std::fopen((dir_ / "filler").c_str(), "ab");
        ASSERT_NE(f, nullptr);
        std::setvbuf(f, nullptr, _IONBF, 0);
        const std::string mib(1 << 20, 'x');
        for (std::size_t chunk : {std::size_t{1} << 20, std::size_t{4096}, std::size_t{1}})
            while (std::fwrite(mib.data(), 1, chunk, f) == chunk) {
            }
        std::fclose(f);
    }
    void free_space() { std::filesystem::remove(dir_ / "filler"); }

  private:
    std::filesystem::path dir_;
    bool mounted_ = false;
    std::string why_;
};

json small_job(const std::string& label) {
    json j = example_job("tensile-small");
    j["label"] = label;
    return j;
}

// Submits until the store has no room left (SQLite may first fill space its files already hold); returns
// the first answer that is not 201, after at most `tries`.
HttpResult submit_until_refused(const HttpClient& c, int tries) {
    HttpResult r;
    for (int i = 0; i < tries; ++i) {
        r = c.request("POST", "/v1/jobs", small_job("filling " + std::to_string(i)).dump());
        if (r.status != 201) return r;
    }
    return r;
}

void expect_insufficient_storage(const HttpResult& r) {
    ASSERT_EQ(r.status, 507) << r.body;
    EXPECT_EQ(r.header("content-type"), "application/problem+json");
    EXPECT_EQ(r.json()["type"], "urn:gmdem:problem:insufficient-storage");
    EXPECT_FALSE(r.header("retry-after").empty());
}

}  // namespace

TEST(DaemonDiskFull, WritesAnswer507ReadsWorkAndARestartOnTheFullDiskStarts) {
    SmallDisk disk("24m");
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here: " << disk.why();
    const auto data = disk.dir() / "data";
    std::string first;
    {
        Daemon d(data, {"--workers", "0"});
        d.start();
        ASSERT_TRUE(d.wait_healthy());
        auto c = d.client();
        auto r = c.request("POST", "/v1/jobs", small_job("before").dump());
        ASSERT_EQ(r.status, 201) << r.body;
        first = r.json()["id"];
        disk.fill();
        expect_insufficient_storage(submit_until_refused(c, 3000));
        EXPECT_EQ(c.request("GET", "/v1/jobs/" + first).status, 200);
        EXPECT_EQ(c.request("GET", "/v1/jobs?page_size=5").status, 200);
        EXPECT_EQ(c.request("GET", "/v1/health").status, 200);
        d.signal(SIGTERM);
        EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
    }
    Daemon d(data, {"--workers", "0"});
    d.start();
    ASSERT_TRUE(d.wait_healthy()) << "the daemon did not start on the full disk";
    auto c = d.client();
    EXPECT_EQ(c.request("GET", "/v1/jobs/" + first).json()["status"], "queued");
    EXPECT_EQ(c.request("GET", "/v1/parameter-sets/meidani2017-hdpe").status, 200);
    expect_insufficient_storage(submit_until_refused(c, 3000));
    disk.free_space();
    EXPECT_EQ(c.request("POST", "/v1/jobs", small_job("after").dump()).status, 201);
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
}

TEST(DaemonDiskFull, AJobLeftRunningByACrashOnTheFullDiskIsRecoveredOnceThereIsSpace) {
    SmallDisk disk("24m");
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here: " << disk.why();
    const auto data = disk.dir() / "data";
    std::string id;
    {
        Daemon d(data, {"--workers", "1"});
        d.start();
        ASSERT_TRUE(d.wait_healthy());
        auto c = d.client();
        json slow = small_job("slow");
        slow["loading"]["numerical_speed_mm_s"] = 5;
        id = c.request("POST", "/v1/jobs", slow.dump()).json()["id"];
        ASSERT_EQ(wait_status(c, id, "running", std::chrono::seconds(30))["status"], "running");
        // The result file being written is not an artifact yet.
        const json listed = c.request("GET", "/v1/jobs/" + id + "/artifacts").json();
        EXPECT_TRUE(listed["artifacts"].empty()) << listed.dump();
        EXPECT_EQ(c.request("GET", "/v1/jobs/" + id + "/artifacts/result.h5.tmp").status, 404);
        disk.fill();
        expect_insufficient_storage(submit_until_refused(c, 3000));
        d.signal(SIGKILL);
        EXPECT_EQ(d.wait_exit(std::chrono::seconds(5)), 128 + SIGKILL);
    }
    Daemon d(data, {"--workers", "1"});
    d.start();
    ASSERT_TRUE(d.wait_healthy()) << "the daemon did not start on the full disk";
    auto c = d.client();
    EXPECT_EQ(c.request("GET", "/v1/jobs/" + id).json()["status"], "running");  // not recorded yet
    disk.free_space();
    // The recovery is retried every 5 s: the job goes back to the queue (no attempt used) and runs again.
    json job;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < end) {
        job = c.request("GET", "/v1/jobs/" + id).json();
        if (job.value("interruptions", 0) == 1) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    EXPECT_EQ(job["interruptions"], 1) << job.dump();
    EXPECT_LE(job["attempts"].get<int>(), 1) << job.dump();
    EXPECT_EQ(c.request("POST", "/v1/jobs/" + id + ":cancel").status / 100, 2);
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
}

TEST(DaemonDiskFull, AJobThatFinishesWhileTheStoreIsFullIsRecordedOnceThereIsSpace) {
    SmallDisk disk("24m");
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here: " << disk.why();
    // Only the store's disk fills: the worker's result goes to a shared folder elsewhere.
    const auto shared = temp_dir("gmdem-disk-full-shared");
    Daemon d(disk.dir() / "data", {"--workers", "1", "--shared-dir", shared.string()});
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    auto c = d.client();
    json job = small_job("finishes on a full disk");
    job["loading"]["numerical_speed_mm_s"] = 100;  // a few seconds
    const std::string id = c.request("POST", "/v1/jobs", job.dump()).json()["id"];
    ASSERT_EQ(wait_status(c, id, "running", std::chrono::seconds(30))["status"], "running");
    disk.fill();
    expect_insufficient_storage(submit_until_refused(c, 3000));
    // The worker commits its result; the store cannot record it yet.
    const auto summary = shared / "artifacts" / id / "summary.json";
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!std::filesystem::exists(summary) && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ASSERT_TRUE(std::filesystem::exists(summary));
    std::this_thread::sleep_for(std::chrono::seconds(2));
    EXPECT_EQ(c.request("GET", "/v1/jobs/" + id).json()["status"], "running");
    disk.free_space();
    const json done = wait_status(c, id, "succeeded", std::chrono::seconds(20));
    EXPECT_EQ(done["status"], "succeeded") << done.dump();
    // Its event stream ends with the final status instead of waiting for ever.
    const auto events = c.request("GET", "/v1/jobs/" + id + "/events");
    EXPECT_NE(events.body.find("succeeded"), std::string::npos) << events.body;
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
    std::filesystem::remove_all(shared);
}
