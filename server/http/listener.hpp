#pragma once
// Accepts connections and starts a Session for each, on its own strand. Never a busy loop when accept fails:
// out of file descriptors (EMFILE, ENFILE) or memory, it waits (10 ms, doubling to 1 s) before trying again,
// logs at most one line per 10 s, and answers the waiting client 503 through a descriptor kept in reserve for
// that. Over max_connections, a new connection is answered 503 with Retry-After and closed.
#include <chrono>
#include <memory>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include "server/http/session.hpp"
#include "server/util/rate_limited_log.hpp"

namespace gmdem::server::http {

class Listener : public std::enable_shared_from_this<Listener> {
  public:
    Listener(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint,
             api::RequestHandler& handler, ConnectionTracker& tracker, SessionOptions options,
             std::size_t max_connections);
    ~Listener();
    void run();
    void stop();  // closes the acceptor: no new connections
    std::uint16_t port() const;

  private:
    void do_accept();
    void on_accept(boost::beast::error_code ec, boost::asio::ip::tcp::socket socket);
    void refuse_one_waiting();  // out of descriptors: answer one queued client 503 with the reserve one
    boost::asio::io_context& ioc_;
    boost::asio::ip::tcp::acceptor acceptor_;
    boost::asio::steady_timer backoff_timer_;
    api::RequestHandler& handler_;
    ConnectionTracker& tracker_;
    SessionOptions options_;
    std::size_t max_connections_;
    std::chrono::milliseconds backoff_{0};
    int reserve_fd_ = -1;
    RateLimitedLog accept_log_{std::chrono::seconds(10)};
};

// The whole answer a refused connection gets (503 problem+json, Retry-After, Connection: close).
std::string service_unavailable_response(const std::string& detail, int retry_after_s);

}  // namespace gmdem::server::http
