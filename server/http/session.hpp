#pragma once
// One HTTP/1.1 connection (Beast advanced-server style): read with a timeout and a body limit, hand the
// request to the pure handler, write the answer (string, file or event stream), keep alive or close.
#include <chrono>
#include <memory>
#include <optional>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>

#include "server/api/request_handler.hpp"
#include "server/http/connection_tracker.hpp"

namespace gmdem::server::http {

struct SessionOptions {
    std::size_t body_limit_bytes = 1 << 20;
    std::chrono::seconds read_timeout{30};
    std::chrono::milliseconds events_poll{250};  // streams without a subscription poll this often
    std::size_t max_event_streams = 1024;        // more at once are answered 503 with Retry-After
};

class Session : public Drainable, public std::enable_shared_from_this<Session> {
  public:
    Session(boost::asio::ip::tcp::socket&& socket, api::RequestHandler& handler, ConnectionTracker& tracker,
            SessionOptions options);
    ~Session() override;
    void run();
    void drain() override;

  private:
    void do_read();
    void on_header(boost::beast::error_code ec, std::size_t bytes);
    void on_read(boost::beast::error_code ec, std::size_t bytes);
    void send(Response&& response, bool keep_alive, bool head);
    void on_write(bool close, boost::beast::error_code ec, std::size_t bytes);
    void start_events(std::shared_ptr<EventStream> events);
    void poll_events(std::shared_ptr<EventStream> events);
    void wait_events(std::shared_ptr<EventStream> events);
    void wake_events();
    void do_close();

    boost::beast::tcp_stream stream_;
    boost::beast::flat_buffer buffer_;
    std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
    std::shared_ptr<void> response_;  // keeps the message being written alive
    boost::asio::steady_timer timer_;
    api::RequestHandler& handler_;
    ConnectionTracker& tracker_;
    SessionOptions options_;
    std::string remote_;
    bool busy_ = false;
    bool draining_ = false;
    bool closed_ = false;
    bool holds_stream_slot_ = false;  // counted in tracker_'s event streams
    bool waiting_events_ = false;     // timer_ armed until the next poll
    bool wake_pending_ = false;       // woken while not waiting: poll again at once
    std::shared_ptr<void> events_subscription_;
};

}  // namespace gmdem::server::http
