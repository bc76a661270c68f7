// Raw bytes -> Beast's HTTP request parser (1 MiB body limit, as the session) -> the framing check the
// session makes (transfer codings) -> the pure handler.
#include <cstddef>
#include <cstdint>

#include <boost/asio/buffer.hpp>
#include <boost/beast/http/parser.hpp>

#include "fuzz_app.hpp"
#include "server/http/beast_request.hpp"
#include "server/http/request_framing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto& app = gmdem::fuzz::FuzzApp::get();
    boost::beast::http::request_parser<boost::beast::http::string_body> parser;
    parser.body_limit(1 << 20);
    parser.eager(true);
    boost::beast::error_code ec;
    std::size_t used = 0;
    while (used < size && !parser.is_done()) {
        const std::size_t n = parser.put(boost::asio::buffer(data + used, size - used), ec);
        if (ec || n == 0) break;
        used += n;
    }
    if (!parser.is_done()) {
        parser.put_eof(ec);
        if (ec || !parser.is_done()) return 0;
    }
    if (gmdem::server::http::check_request_framing(parser.get())) return 0;  // answered 400 and closed
    auto response = app.handler->handle(gmdem::server::http::from_beast(parser.get(), "fuzz"));
    if (response.events) response.events->poll();
    return 0;
}
