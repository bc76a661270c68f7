#pragma once
// Accepts connections and starts a Session for each, on its own strand.
#include <memory>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "server/http/session.hpp"

namespace gmdem::server::http {

class Listener : public std::enable_shared_from_this<Listener> {
  public:
    Listener(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint,
             api::RequestHandler& handler, ConnectionTracker& tracker, SessionOptions options);
    void run();
    void stop();  // closes the acceptor: no new connections
    std::uint16_t port() const;

  private:
    void do_accept();
    void on_accept(boost::beast::error_code ec, boost::asio::ip::tcp::socket socket);
    boost::asio::io_context& ioc_;
    boost::asio::ip::tcp::acceptor acceptor_;
    api::RequestHandler& handler_;
    ConnectionTracker& tracker_;
    SessionOptions options_;
};

}  // namespace gmdem::server::http
