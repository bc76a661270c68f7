#include "server/http/listener.hpp"

#include <iostream>

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core/bind_handler.hpp>

namespace gmdem::server::http {

namespace net = boost::asio;
using tcp = net::ip::tcp;

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint, api::RequestHandler& handler,
                   ConnectionTracker& tracker, SessionOptions options)
    : ioc_(ioc), acceptor_(net::make_strand(ioc)), handler_(handler), tracker_(tracker), options_(options) {
    acceptor_.open(endpoint.protocol());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind(endpoint);  // throws system_error (e.g. address in use) to the caller
    acceptor_.listen(net::socket_base::max_listen_connections);
}

void Listener::run() {
    do_accept();
}

void Listener::stop() {
    net::post(acceptor_.get_executor(), [self = shared_from_this()] {
        boost::beast::error_code ec;
        self->acceptor_.close(ec);
    });
}

std::uint16_t Listener::port() const {
    return acceptor_.local_endpoint().port();
}

void Listener::do_accept() {
    acceptor_.async_accept(net::make_strand(ioc_),
                           boost::beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(boost::beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (ec) {
        std::cerr << "gmdemd: accept: " << ec.message() << "\n";
    } else {
        auto session = std::make_shared<Session>(std::move(socket), handler_, tracker_, options_);
        tracker_.add(session);
        session->run();
    }
    do_accept();
}

}  // namespace gmdem::server::http
