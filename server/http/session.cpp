#include "server/http/session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/file_body.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>

#include "server/http/beast_request.hpp"
#include "server/http/problem.hpp"
#include "server/http/request_framing.hpp"

namespace gmdem::server::http {

namespace beast = boost::beast;
namespace bhttp = boost::beast::http;
namespace net = boost::asio;

Session::Session(net::ip::tcp::socket&& socket, api::RequestHandler& handler, ConnectionTracker& tracker,
                 SessionOptions options)
    : stream_(std::move(socket)),
      timer_(stream_.get_executor()),
      handler_(handler),
      tracker_(tracker),
      options_(options) {
    beast::error_code ec;
    auto ep = stream_.socket().remote_endpoint(ec);
    if (!ec) remote_ = ep.address().to_string() + ":" + std::to_string(ep.port());
}

Session::~Session() {
    events_subscription_.reset();  // before the members the wake callback posts to go away
    if (holds_stream_slot_) tracker_.close_stream();
}

void Session::run() {
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&Session::do_read, shared_from_this()));
}

void Session::drain() {
    net::post(stream_.get_executor(), [self = shared_from_this()] {
        self->draining_ = true;
        if (!self->busy_) self->do_close();  // idle keep-alive connection, or an event stream: close now
    });
}

void Session::do_read() {
    if (draining_ || tracker_.draining()) return do_close();
    busy_ = false;
    parser_.emplace();
    parser_->body_limit(options_.body_limit_bytes);
    stream_.expires_after(options_.read_timeout);
    // The header first: a request with ambiguous framing is refused before its body is read at all.
    bhttp::async_read_header(stream_, buffer_, *parser_,
                             beast::bind_front_handler(&Session::on_header, shared_from_this()));
}

void Session::on_header(beast::error_code ec, std::size_t bytes) {
    if (!ec) {
        // Bytes after a request with ambiguous framing are never read as another request: answer and close.
        if (auto bad = check_request_framing(parser_->get())) {
            busy_ = true;
            return send(std::move(*bad), false, false);
        }
        if (!parser_->is_done())
            return bhttp::async_read(stream_, buffer_, *parser_,
                                     beast::bind_front_handler(&Session::on_read, shared_from_this()));
    }
    on_read(ec, bytes);
}

void Session::on_read(beast::error_code ec, std::size_t) {
    if (ec == bhttp::error::end_of_stream || ec == net::error::operation_aborted) return do_close();
    if (ec == bhttp::error::body_limit) {
        busy_ = true;
        return send(problem(413, "too-large", "Request body too large",
                            "bodies are limited to " + std::to_string(options_.body_limit_bytes) + " bytes"),
                    false, false);
    }
    if (ec == beast::error::timeout) return do_close();
    if (ec) {
        busy_ = true;
        return send(problem(400, "bad-request", "Malformed HTTP request", ec.message()), false, false);
    }
    busy_ = true;
    auto& req = parser_->get();
    const bool keep_alive = req.keep_alive();
    const bool head = req.method() == bhttp::verb::head;
    Response res = handler_.handle(from_beast(req, remote_));
    if (res.events) {
        if (tracker_.try_open_stream(options_.max_event_streams)) {
            holds_stream_slot_ = true;
            return start_events(res.events);
        }
        Response busy = problem(503, "too-many-streams", "Too many event streams",
                                "this server has " + std::to_string(options_.max_event_streams) +
                                    " event streams open, its limit for the file descriptors and memory it "
                                    "has; poll GET /v1/jobs/{id} or retry later");
        busy.headers.emplace_back("Retry-After", "5");
        return send(std::move(busy), false, head);  // closed: a refused stream keeps no descriptor
    }
    send(std::move(res), keep_alive, head);
}

void Session::send(Response&& res, bool keep_alive, bool head) {
    const bool close = !keep_alive || draining_ || tracker_.draining();
    auto fill = [&](auto& msg) {
        msg.result(static_cast<unsigned>(res.status));
        msg.version(11);
        msg.set(bhttp::field::server, "gmdemd");
        msg.set(bhttp::field::content_type, res.content_type);
        for (const auto& [k, v] : res.headers) msg.set(k, v);
        msg.keep_alive(!close);
    };
    stream_.expires_after(std::chrono::seconds(60));
    if (res.file) {
        bhttp::file_body::value_type file;
        beast::error_code ec;
        file.open(res.file->c_str(), beast::file_mode::scan, ec);
        if (ec) return send(problem(404, "not-found", "Not found", "artifact vanished"), keep_alive, head);
        auto msg = std::make_shared<bhttp::response<bhttp::file_body>>();
        fill(*msg);
        msg->body() = std::move(file);
        msg->prepare_payload();
        response_ = msg;
        if (head) {
            auto empty = std::make_shared<bhttp::response<bhttp::empty_body>>();
            fill(*empty);
            empty->content_length(msg->body().size());
            response_ = empty;
            return bhttp::async_write(
                stream_, *empty, beast::bind_front_handler(&Session::on_write, shared_from_this(), close));
        }
        return bhttp::async_write(stream_, *msg,
                                  beast::bind_front_handler(&Session::on_write, shared_from_this(), close));
    }
    auto msg = std::make_shared<bhttp::response<bhttp::string_body>>();
    fill(*msg);
    const std::size_t size = res.body.size();
    if (!head) msg->body() = std::move(res.body);
    msg->prepare_payload();
    if (head) msg->content_length(size);
    response_ = msg;
    bhttp::async_write(stream_, *msg,
                       beast::bind_front_handler(&Session::on_write, shared_from_this(), close));
}

void Session::on_write(bool close, beast::error_code ec, std::size_t) {
    response_.reset();
    if (ec || close) return do_close();
    do_read();
}

void Session::start_events(std::shared_ptr<EventStream> events) {
    auto header = std::make_shared<std::string>(
        "HTTP/1.1 200 OK\r\nServer: gmdemd\r\nContent-Type: text/event-stream\r\nCache-Control: no-cache\r\n"
        "X-Accel-Buffering: no\r\nConnection: close\r\n\r\n");
    busy_ = false;  // a stream may be closed at shutdown at any time
    if (events->subscribe) {
        // Called from the store's threads: hop onto this session's strand. The subscription is dropped before
        // the session is destroyed, so a live weak_ptr never points into a destroyed session.
        std::weak_ptr<Session> weak = shared_from_this();
        auto executor = stream_.get_executor();
        events_subscription_ = events->subscribe([weak, executor] {
            net::post(executor, [weak] {
                if (auto self = weak.lock()) self->wake_events();
            });
        });
    }
    stream_.expires_after(std::chrono::seconds(60));
    net::async_write(stream_, net::buffer(*header),
                     [self = shared_from_this(), header, events](beast::error_code ec, std::size_t) {
                         if (ec) return self->do_close();
                         self->poll_events(events);
                     });
}

void Session::poll_events(std::shared_ptr<EventStream> events) {
    if (closed_) return;
    if (draining_ || tracker_.draining()) return do_close();
    wake_pending_ = false;
    EventStream::Chunk chunk;
    try {
        chunk = events->poll();
    } catch (const std::exception&) {
        return do_close();
    }
    auto next = [self = shared_from_this(), events, done = chunk.done, more = chunk.more](
                    beast::error_code ec, std::size_t = 0) {
        if (ec || done) return self->do_close();
        if (more || self->wake_pending_) {
            return net::post(self->stream_.get_executor(), [self, events] { self->poll_events(events); });
        }
        self->wait_events(events);
    };
    if (chunk.text.empty()) return next({});
    auto text = std::make_shared<std::string>(std::move(chunk.text));
    stream_.expires_after(std::chrono::seconds(60));
    net::async_write(stream_, net::buffer(*text),
                     [text, next](beast::error_code ec, std::size_t n) { next(ec, n); });
}

void Session::wait_events(std::shared_ptr<EventStream> events) {
    waiting_events_ = true;
    timer_.expires_after(events->subscribe ? events->idle_poll : options_.events_poll);
    timer_.async_wait([self = shared_from_this(), events](beast::error_code ec) {
        self->waiting_events_ = false;
        if (self->closed_) return;
        if (ec && ec != net::error::operation_aborted) return self->do_close();
        self->poll_events(events);  // the idle interval passed, or wake_events() cut it short
    });
}

void Session::wake_events() {
    if (closed_) return;
    if (waiting_events_)
        timer_.cancel();
    else
        wake_pending_ = true;  // polling or writing now: poll again once that is done
}

void Session::do_close() {
    beast::error_code ec;
    closed_ = true;
    events_subscription_.reset();
    timer_.cancel();
    stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
    stream_.socket().close(ec);
}

}  // namespace gmdem::server::http
