#include "server/http/listener.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <iostream>

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <nlohmann/json.hpp>

namespace gmdem::server::http {

namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {
bool out_of_resources(const boost::beast::error_code& ec) {
    const int v = ec.value();
    return ec.category() == boost::system::system_category() &&
           (v == EMFILE || v == ENFILE || v == ENOBUFS || v == ENOMEM);
}
// Writes the whole answer and closes. What the client already sent is read first (without waiting): closing
// with unread bytes makes the kernel send a reset, which can destroy the answer before the client reads it.
void answer_and_close(tcp::socket& socket, const std::string& answer) {
    boost::beast::error_code ec;
    net::write(socket, net::buffer(answer), ec);
    socket.non_blocking(true, ec);
    char sink[4096];
    for (int i = 0; i < 16 && !ec; ++i) socket.read_some(net::buffer(sink), ec);
    socket.shutdown(tcp::socket::shutdown_send, ec);
    socket.close(ec);
}

}  // namespace

std::string service_unavailable_response(const std::string& detail, int retry_after_s) {
    const std::string body = nlohmann::json{
        {"type", "urn:gmdem:problem:unavailable"},
        {"title", "Service unavailable"},
        {"status", 503},
        {"detail", detail}}.dump();
    return "HTTP/1.1 503 Service Unavailable\r\nServer: gmdemd\r\nContent-Type: application/problem+json\r\n"
           "Retry-After: " +
           std::to_string(retry_after_s) +
           "\r\nConnection: close\r\nContent-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint, api::RequestHandler& handler,
                   ConnectionTracker& tracker, SessionOptions options, std::size_t max_connections)
    : ioc_(ioc),
      acceptor_(net::make_strand(ioc)),
      backoff_timer_(acceptor_.get_executor()),
      handler_(handler),
      tracker_(tracker),
      options_(options),
      max_connections_(max_connections) {
    acceptor_.open(endpoint.protocol());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind(endpoint);  // throws system_error (e.g. address in use) to the caller
    acceptor_.listen(net::socket_base::max_listen_connections);
    acceptor_.non_blocking(true);  // refuse_one_waiting() accepts synchronously and must not block
    reserve_fd_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
}

Listener::~Listener() {
    if (reserve_fd_ >= 0) ::close(reserve_fd_);
}

void Listener::run() {
    do_accept();
}

void Listener::stop() {
    net::post(acceptor_.get_executor(), [self = shared_from_this()] {
        boost::beast::error_code ec;
        self->acceptor_.close(ec);
        self->backoff_timer_.cancel();
    });
}

std::uint16_t Listener::port() const {
    return acceptor_.local_endpoint().port();
}

void Listener::do_accept() {
    acceptor_.async_accept(net::make_strand(ioc_),
                           boost::beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::refuse_one_waiting() {
    if (reserve_fd_ < 0) return;
    ::close(reserve_fd_);
    reserve_fd_ = -1;
    boost::beast::error_code ec;
    tcp::socket socket(ioc_);
    acceptor_.accept(socket, ec);
    if (!ec)
        answer_and_close(socket, service_unavailable_response(
                                     "the server is out of file descriptors; retry in a few seconds", 5));
    reserve_fd_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
}

void Listener::on_accept(boost::beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (ec) {
        // Retrying at once would spin: the listening socket stays readable while the backlog has clients.
        if (auto suppressed = accept_log_.admit(std::chrono::steady_clock::now()))
            std::cerr << "gmdemd: accept: " + ec.message() +
                             (*suppressed ? " (" + std::to_string(*suppressed) + " more since the last line)"
                                          : std::string()) +
                             "; backing off\n";
        if (out_of_resources(ec)) refuse_one_waiting();
        backoff_ = std::min(std::chrono::milliseconds(1000),
                            backoff_.count() == 0 ? std::chrono::milliseconds(10) : backoff_ * 2);
        backoff_timer_.expires_after(backoff_);
        backoff_timer_.async_wait([self = shared_from_this()](boost::beast::error_code wait_ec) {
            if (!wait_ec && self->acceptor_.is_open()) self->do_accept();
        });
        return;
    }
    backoff_ = std::chrono::milliseconds(0);
    if (tracker_.live() >= max_connections_) {
        answer_and_close(socket, service_unavailable_response(
                                     "this server has " + std::to_string(max_connections_) +
                                         " connections open, its limit for the file descriptors it has; "
                                         "retry in a few seconds",
                                     5));
    } else {
        auto session = std::make_shared<Session>(std::move(socket), handler_, tracker_, options_);
        tracker_.add(session);
        session->run();
    }
    do_accept();
}

}  // namespace gmdem::server::http
