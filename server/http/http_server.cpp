#include "server/http/http_server.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <charconv>
#include <stdexcept>
#include <thread>
#include <vector>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "server/http/listener.hpp"

namespace gmdem::server::http {

namespace net = boost::asio;

struct HttpServer::Impl {
    ServerOptions options;
    FdBudget budget;
    ConnectionTracker tracker;  // before ioc: sessions destroyed with ioc's queued handlers still use it
    net::io_context ioc;
    net::executor_work_guard<net::io_context::executor_type> work{ioc.get_executor()};
    std::shared_ptr<Listener> listener;
    std::vector<std::thread> threads;
    explicit Impl(int threads_hint) : ioc(threads_hint) {}
};

HttpServer::HttpServer(api::RequestHandler& handler, ServerOptions options)
    : impl_(std::make_unique<Impl>(options.io_threads)) {
    impl_->options = options;
    impl_->budget = fd_budget(options.max_connections, options.max_event_streams);
    const auto address = net::ip::make_address(options.host);
    SessionOptions so;
    so.body_limit_bytes = options.body_limit_bytes;
    so.read_timeout = options.read_timeout;
    so.max_event_streams = impl_->budget.max_event_streams;
    impl_->listener = std::make_shared<Listener>(impl_->ioc, net::ip::tcp::endpoint(address, options.port),
                                                 handler, impl_->tracker, so, impl_->budget.max_connections);
}

FdBudget fd_budget(std::size_t requested_connections, std::size_t requested_streams) {
    FdBudget b;
    rlimit lim{};
    b.fd_limit = ::getrlimit(RLIMIT_NOFILE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY
                     ? static_cast<std::size_t>(lim.rlim_cur)
                     : 1u << 20;
    const std::size_t reserve = std::max<std::size_t>(48, b.fd_limit / 8);
    b.max_connections = requested_connections > 0  ? requested_connections
                        : b.fd_limit > reserve + 8 ? std::min<std::size_t>(16384, b.fd_limit - reserve)
                                                   : 8;
    b.max_event_streams =
        requested_streams > 0
            ? requested_streams
            : std::min<std::size_t>(4096, std::max<std::size_t>(1, b.max_connections * 3 / 4));
    return b;
}

const FdBudget& HttpServer::budget() const {
    return impl_->budget;
}

HttpServer::~HttpServer() {
    stop(std::chrono::milliseconds(0));
}

void HttpServer::start() {
    impl_->listener->run();
    for (int i = 0; i < std::max(1, impl_->options.io_threads); ++i)
        impl_->threads.emplace_back([this] { impl_->ioc.run(); });
}

std::uint16_t HttpServer::port() const {
    return impl_->listener->port();
}

void HttpServer::stop(std::chrono::milliseconds grace) {
    if (impl_->threads.empty()) return;
    impl_->listener->stop();
    impl_->tracker.drain_all();
    impl_->work.reset();
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (impl_->tracker.live() > 0 && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    impl_->ioc.stop();
    for (auto& t : impl_->threads) t.join();
    impl_->threads.clear();
}

void parse_listen_address(const std::string& text, std::string& host, std::uint16_t& port) {
    std::string h, p;
    if (!text.empty() && text[0] == '[') {
        const auto close = text.find(']');
        if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
            throw std::invalid_argument("--listen: expected [IPV6]:PORT, got '" + text + "'");
        h = text.substr(1, close - 1);
        p = text.substr(close + 2);
    } else {
        const auto colon = text.rfind(':');
        if (colon == std::string::npos)
            throw std::invalid_argument("--listen: expected HOST:PORT, got '" + text + "'");
        h = text.substr(0, colon);
        p = text.substr(colon + 1);
    }
    if (h.empty()) h = "127.0.0.1";
    unsigned value = 0;
    auto [end, ec] = std::from_chars(p.data(), p.data() + p.size(), value);
    if (ec != std::errc() || end != p.data() + p.size() || value > 65535)
        throw std::invalid_argument("--listen: bad port '" + p + "'");
    boost::system::error_code aec;
    net::ip::make_address(h, aec);
    if (aec) throw std::invalid_argument("--listen: '" + h + "' is not an IP address");
    host = h;
    port = static_cast<std::uint16_t>(value);
}

}  // namespace gmdem::server::http
