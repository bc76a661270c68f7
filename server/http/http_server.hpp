#pragma once
// The network side as one object, without Beast in its header: N I/O threads, a listener, sessions.
// Simulations never run here; the handler only reads and writes the store.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "server/api/request_handler.hpp"

namespace gmdem::server::http {

struct ServerOptions {
    std::string host = "127.0.0.1";
    std::uint16_t port = 8080;  // 0 = any free port (see port())
    int io_threads = 2;
    std::size_t body_limit_bytes = 1 << 20;
    std::chrono::seconds read_timeout{30};
    // 0: derived from the file descriptor limit (fd_budget below).
    std::size_t max_connections = 0;
    std::size_t max_event_streams = 0;
};

// How many connections and event streams the server takes at once: the soft RLIMIT_NOFILE less a reserve
// for what is not a connection (the store's files, running jobs' result files, the listener; an eighth of
// the limit, at least 48) and at most 16384 (memory: some KiB of buffers each); streams at most three
// quarters of the connections (the rest stays for health checks and submissions) and at most 4096.
struct FdBudget {
    std::size_t fd_limit = 0, max_connections = 0, max_event_streams = 0;
};
FdBudget fd_budget(std::size_t requested_connections, std::size_t requested_streams);

class HttpServer {
  public:
    HttpServer(api::RequestHandler& handler, ServerOptions options);  // binds; throws if it cannot
    ~HttpServer();
    void start();
    std::uint16_t port() const;
    const FdBudget& budget() const;
    // Stop accepting, close idle connections, let in-flight answers finish (up to grace), then stop.
    void stop(std::chrono::milliseconds grace);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// "127.0.0.1:8080", "[::1]:8080", ":8080" -> host and port; throws std::invalid_argument.
void parse_listen_address(const std::string& text, std::string& host, std::uint16_t& port);

}  // namespace gmdem::server::http
