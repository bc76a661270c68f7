// The real gmdemd over sockets under hostile or heavy use: a deeply nested body, smuggling-shaped transfer
// codings, cross-site requests, file descriptors running out, hundreds of idle event streams. It answers
// each with a clear HTTP error and keeps serving; running jobs are not disturbed.
#include <sys/socket.h>
#include <sys/time.h>

#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>

#include "daemon_process.hpp"
#include "test_app.hpp"

using namespace gmdem::test;
using nlohmann::json;

namespace {

json slow_tensile() {
    json j = example_job("tensile-small");
    j["loading"]["numerical_speed_mm_s"] = 5;  // minutes: long enough to be running throughout a test
    j["label"] = "slow";
    return j;
}

std::size_t count_of(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

// A connection held open by the test: the answer's status line and headers, read with a timeout.
class HeldConnection {
  public:
    HeldConnection(boost::asio::io_context& ioc, unsigned short port) : socket_(ioc) {
        boost::system::error_code ec;
        socket_.connect({boost::asio::ip::make_address("127.0.0.1"), port}, ec);
        connected_ = !ec;
        timeval tv{5, 0};
        ::setsockopt(socket_.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    }
    bool connected() const { return connected_; }
    void send(const std::string& bytes) {
        boost::system::error_code ec;
        boost::asio::write(socket_, boost::asio::buffer(bytes), ec);
    }
    // Everything up to the end of the headers ("" if the connection closed or nothing came in time).
    std::string read_head() { return read_until("\r\n\r\n"); }
    // Everything read so far once `text` came (or the connection closed, or 5 s passed without a byte).
    std::string read_until(const std::string& text) {
        boost::system::error_code ec;
        boost::asio::read_until(socket_, buffer_, text, ec);
        return std::string(boost::asio::buffers_begin(buffer_.data()),
                           boost::asio::buffers_end(buffer_.data()));
    }

    // What has arrived already, without waiting.
    std::string available_now() {
        char buf[4096];
        const auto n = ::recv(socket_.native_handle(), buf, sizeof buf, MSG_DONTWAIT);
        return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    }

  private:
    boost::asio::ip::tcp::socket socket_;
    boost::asio::streambuf buffer_;
    bool connected_ = false;
};

std::string events_request(const std::string& id) {
    return "GET /v1/jobs/" + id + "/events HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\n\r\n";
}

}  // namespace

TEST(DaemonHardening, ADeeplyNestedBodyNeitherCrashesTheDaemonNorDisturbsARunningJob) {
    DaemonFixture f({"--workers", "1"}, "gmdem-deep");
    auto c = f.daemon.client();
    const std::string id = c.request("POST", "/v1/jobs", slow_tensile().dump()).json()["id"];
    ASSERT_EQ(wait_status(c, id, "running", std::chrono::seconds(30))["status"], "running");
    // A sweep whose override value nests 47,600 arrays: under 100 KB, within the body limit.
    const std::string body = R"({"kind":"sweep","base":)" + example_job("tensile-small").dump() +
                             R"(,"overrides":[{"label":)" + std::string(47'600, '[') +
                             std::string(47'600, ']') + "}]}";
    ASSERT_LT(body.size(), 100'000u);
    for (int i = 0; i < 3; ++i) {
        const std::string answer = c.raw(
            "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nConnection: "
            "close\r\nContent-Length: " +
            std::to_string(body.size()) + "\r\n\r\n" + body);
        ASSERT_EQ(answer.rfind("HTTP/1.1 400", 0), 0u) << answer.substr(0, 300);
        EXPECT_NE(answer.find("urn:gmdem:problem:too-deep"), std::string::npos) << answer.substr(0, 600);
        EXPECT_NE(answer.find("64 levels"), std::string::npos);
    }
    EXPECT_EQ(c.request("GET", "/v1/health").status, 200);
    const json job = c.request("GET", "/v1/jobs/" + id).json();
    EXPECT_EQ(job["status"], "running") << job.dump();
    EXPECT_EQ(job["attempts"], 1);
    EXPECT_EQ(job["interruptions"], 0);
    EXPECT_EQ(c.request("POST", "/v1/jobs/" + id + ":cancel").status, 202);
}

TEST(DaemonHardening, TransferCodingsOtherThanOneChunkedAreRefusedAndTheConnectionCloses) {
    DaemonFixture f({"--workers", "0"}, "gmdem-te");
    auto c = f.daemon.client();
    const std::string smuggled = "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    for (const std::string coding : {"xchunked", "chunked, identity", "identity", "gzip, chunked"}) {
        const std::string answer = c.raw(
            "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
            "Transfer-Encoding: " +
            coding + "\r\n\r\n" + smuggled);
        EXPECT_EQ(answer.rfind("HTTP/1.1 400", 0), 0u) << coding << ": " << answer.substr(0, 300);
        EXPECT_NE(answer.find("bad-transfer-encoding"), std::string::npos) << coding << ": " << answer;
        EXPECT_EQ(count_of(answer, "HTTP/1.1 "), 1u) << coding << ": the body was read as a request:\n"
                                                     << answer;
    }
    // Two Transfer-Encoding fields, or one beside a Content-Length: refused as well.
    for (const std::string headers : {"Transfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n",
                                      "Transfer-Encoding: chunked\r\nContent-Length: 7\r\n"}) {
        const std::string answer =
            c.raw("POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\n" + headers +
                  "Content-Type: application/json\r\n\r\n2\r\n{}\r\n0\r\n\r\n" + smuggled);
        EXPECT_EQ(answer.rfind("HTTP/1.1 400", 0), 0u) << answer.substr(0, 300);
        EXPECT_EQ(count_of(answer, "HTTP/1.1 "), 1u) << answer;
    }
    // A single chunked coding is read as such.
    const std::string job = example_job("tensile-small").dump();
    char size[16];
    std::snprintf(size, sizeof size, "%zx", job.size());
    const std::string answer = c.raw(
        "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nConnection: close\r\n"
        "Transfer-Encoding: chunked\r\n\r\n" +
        std::string(size) + "\r\n" + job + "\r\n0\r\n\r\n");
    EXPECT_EQ(answer.rfind("HTTP/1.1 201", 0), 0u) << answer.substr(0, 300);
}

TEST(DaemonHardening, CrossSiteRequestsGet403UnlessTheOriginIsAllowed) {
    DaemonFixture f({"--workers", "0", "--allow-origin", "http://ui.example:3000"}, "gmdem-origin");
    auto c = f.daemon.client();
    const std::string job = example_job("tensile-small").dump();
    auto r = c.request("POST", "/v1/jobs", job, {{"Origin", "http://evil.example"}});
    EXPECT_EQ(r.status, 403) << r.body;
    EXPECT_EQ(r.json()["type"], "urn:gmdem:problem:cross-site");
    EXPECT_EQ(c.request("POST", "/v1/jobs", job, {{"Sec-Fetch-Site", "cross-site"}}).status, 403);
    EXPECT_EQ(c.request("POST", "/v1/jobs", job, {{"Origin", "http://ui.example:3000"}}).status, 201);
    const std::string self = "http://127.0.0.1:" + std::to_string(f.daemon.port());
    EXPECT_EQ(c.request("POST", "/v1/jobs", job, {{"Origin", self}}).status, 201);
    // A form post, what a page can send cross-site without a preflight, is not JSON.
    r = c.request("POST", "/v1/jobs", job, {{"Content-Type", "text/plain"}});
    EXPECT_EQ(r.status, 415) << r.body;
}

TEST(DaemonHardening, EventStreamsBeyondTheDescriptorBudgetGet503WhileHealthStillAnswers) {
    auto dir = temp_dir("gmdem-fd-budget");
    Daemon d(dir, {"--workers", "2"});
    d.set_fd_limit(128);  // budget: 128 - 48 reserved = 80 connections, 60 of them event streams
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    const std::string id = d.client().request("POST", "/v1/jobs", slow_tensile().dump()).json()["id"];
    boost::asio::io_context ioc;
    std::vector<std::unique_ptr<HeldConnection>> streams;
    int ok = 0, refused = 0, other = 0;
    for (int i = 0; i < 150; ++i) {
        auto conn = std::make_unique<HeldConnection>(ioc, d.port());
        conn->send(events_request(id));
        const std::string head = conn->read_head();
        if (head.rfind("HTTP/1.1 200", 0) == 0) {
            ++ok;
        } else if (head.rfind("HTTP/1.1 503", 0) == 0) {
            ++refused;
            EXPECT_NE(head.find("Retry-After: 5"), std::string::npos) << head;
        } else {
            ++other;
            ADD_FAILURE() << "stream " << i << " got: " << head.substr(0, 200);
        }
        streams.push_back(std::move(conn));
    }
    EXPECT_EQ(ok, 60);
    EXPECT_EQ(refused, 90);
    EXPECT_EQ(other, 0);
    // Refused streams were closed: health still has room while every stream slot is taken.
    EXPECT_EQ(d.client().request("GET", "/v1/health").status, 200);
    // A job submitted now runs to its end: its worker has a descriptor table of its own.
    auto c = d.client();
    const std::string small = c.request("POST", "/v1/jobs", example_job("tensile-small").dump()).json()["id"];
    EXPECT_EQ(wait_status(c, small, "succeeded", std::chrono::seconds(60))["status"], "succeeded");
    streams.clear();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_EQ(d.client().request("GET", "/v1/health").status, 200);
    EXPECT_EQ(d.client().request("GET", "/v1/jobs/" + id).status, 200);
    EXPECT_EQ(d.client().request("POST", "/v1/jobs/" + id + ":cancel").status, 202);
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
    std::filesystem::remove_all(dir);
}

TEST(DaemonHardening, AcceptFailingForWantOfDescriptorsBacksOffWithoutFloodingTheLog) {
    auto dir = temp_dir("gmdem-emfile");
    // A budget above the limit, so that accept() itself runs out of descriptors.
    Daemon d(dir, {"--workers", "0", "--max-connections", "1000", "--max-event-streams", "1000"});
    d.set_fd_limit(64);
    d.start();
    ASSERT_TRUE(d.wait_healthy());
    boost::asio::io_context ioc;
    std::vector<std::unique_ptr<HeldConnection>> idle;
    for (int i = 0; i < 120; ++i) idle.push_back(std::make_unique<HeldConnection>(ioc, d.port()));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const double cpu0 = d.cpu_seconds();
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const double cpu = d.cpu_seconds() - cpu0;
    EXPECT_LT(cpu, 0.3) << "accept is spinning: " << cpu << " s of CPU in 3 s";
    const std::string log = d.log_text();
    EXPECT_GE(count_of(log, "gmdemd: accept: "), 1u) << log.substr(0, 2000);
    EXPECT_LE(count_of(log, "gmdemd: accept: "), 2u) << log.substr(0, 2000);
    // Clients waiting while descriptors ran out were told so (the reserve descriptor answers them) rather
    // than left hanging.
    int told = 0;
    for (auto& conn : idle)
        if (conn->available_now().rfind("HTTP/1.1 503", 0) == 0) ++told;
    EXPECT_GE(told, 1);
    idle.clear();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the back-off is at most 1 s
    EXPECT_EQ(d.client().request("GET", "/v1/health").status, 200);
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait_exit(std::chrono::seconds(10)), 0);
    std::filesystem::remove_all(dir);
}

TEST(DaemonHardening, IdleEventStreamsCostAlmostNoCpu) {
    DaemonFixture f({"--workers", "0", "--max-event-streams", "1000"}, "gmdem-idle-streams");
    const std::string id = f.daemon.client().request("POST", "/v1/jobs", slow_tensile().dump()).json()["id"];
    boost::asio::io_context ioc;
    std::vector<std::unique_ptr<HeldConnection>> streams;
    for (int i = 0; i < 300; ++i) {
        streams.push_back(std::make_unique<HeldConnection>(ioc, f.daemon.port()));
        streams.back()->send(events_request(id));
        ASSERT_EQ(streams.back()->read_head().rfind("HTTP/1.1 200", 0), 0u) << "stream " << i;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const double cpu0 = f.daemon.cpu_seconds();
    std::this_thread::sleep_for(std::chrono::seconds(4));
    const double cpu = f.daemon.cpu_seconds() - cpu0;
    // Polling the store for each stream four times a second cost about 1.7 s here.
    EXPECT_LT(cpu, 0.4) << cpu << " s of CPU in 4 s for 300 idle streams";
    // And the streams still hear of their job at once: the cancel reaches them well within a second.
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(f.daemon.client().request("POST", "/v1/jobs/" + id + ":cancel").status, 200);
    for (std::size_t i : {std::size_t{0}, streams.size() / 2, streams.size() - 1})
        EXPECT_NE(streams[i]->read_until("\"status\":\"cancelled\"").find("\"status\":\"cancelled\""),
                  std::string::npos)
            << "stream " << i;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1000));
}

TEST(DaemonHardening, TheDefaultParticleLimitRefusesASpecimenA2CoreMachineCannotFinish) {
    DaemonFixture f({"--workers", "0"}, "gmdem-limit");
    auto c = f.daemon.client();
    // A 150 mm x 300 mm sheet of 0.3 mm spheres: about 6e5 spheres, over three times the paper's largest
    // specimen (the 6-layer block, 171,384).
    json big = example_job("tensile-small");
    big["specimen"]["width_mm"] = 150;
    big["specimen"]["length_mm"] = 300;
    big["specimen"]["grip_length_mm"] = 10;
    big["specimen"]["grip_length_modeled_mm"] = 5;
    const auto answer = c.request("POST", "/v1/jobs", big.dump());
    EXPECT_EQ(answer.status, 422) << answer.body;
    EXPECT_NE(answer.body.find("over the limit of 500000"), std::string::npos) << answer.body;
    EXPECT_EQ(c.request("POST", "/v1/jobs", example_job("paper-block-tensile-6layer").dump()).status, 201);
}
