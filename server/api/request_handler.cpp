#include "server/api/request_handler.hpp"

#include <chrono>
#include <cstdio>

#include "server/api/handlers.hpp"
#include "server/http/auth.hpp"
#include "server/http/cross_site.hpp"
#include "server/http/problem.hpp"
#include "server/store/storage_full.hpp"
#include "server/util/clock.hpp"

namespace gmdem::server::api {

namespace {
// The percent-decoded path and query must be UTF-8: every answer quotes them, and JSON text is UTF-8.
std::optional<http::Response> check_target_encoding(const http::Request& request) {
    std::size_t bad = 0;
    if (!http::is_valid_utf8(request.path(), &bad))
        return http::problem(400, "bad-path", "Bad path",
                             "the request path is not UTF-8 once percent-decoded (byte " +
                                 std::to_string(bad) +
                                 " of the decoded path); percent-encode UTF-8 text only");
    for (const auto& [k, v] : request.query())
        if (!http::is_valid_utf8(k) || !http::is_valid_utf8(v))
            return http::problem(400, "bad-query", "Bad query parameter",
                                 "a query parameter is not UTF-8 once percent-decoded");
    return std::nullopt;
}
}  // namespace

RequestHandler::RequestHandler(ApiContext& context) : context_(context) {
    register_routes(router_, context_);
}

http::Response RequestHandler::route(const http::Request& request) {
    if (request.body.size() > context_.max_body_bytes) {
        auto r = http::problem(413, "too-large", "Request body too large",
                               "bodies are limited to " + std::to_string(context_.max_body_bytes) + " bytes");
        r.route = "unmatched";
        return r;
    }
    if (auto refused = http::check_cross_site(request, context_.cross_site)) {
        refused->route = "cross-site";
        return *refused;
    }
    if (auto denied = http::check_bearer_token(request, context_.token)) {
        denied->route = "unauthorized";
        return *denied;
    }
    if (auto bad = check_target_encoding(request)) {
        bad->route = "unmatched";
        return *bad;
    }
    try {
        return router_.dispatch(request);
    } catch (const std::exception& e) {
        if (is_storage_full(e)) {
            auto r = http::problem(507, "insufficient-storage", "Insufficient storage",
                                   "the server's disk is full; nothing was stored. Reads still work; try "
                                   "again once space is freed");
            r.headers.emplace_back("Retry-After", "60");
            r.route = "error";
            return r;
        }
        // The exception's text is for the operator's log, not the client: it may name internals.
        if (context_.log)
            context_.log(now_rfc3339() + " error answering " + request.method.substr(0, 16) + " " +
                         request.path().substr(0, 200) + ": " + e.what());
        auto r = http::problem(500, "internal-error", "Internal server error",
                               "the server failed to answer this request; its log has the reason");
        r.route = "error";
        return r;
    }
}

http::Response RequestHandler::handle(const http::Request& request) {
    const auto t0 = std::chrono::steady_clock::now();
    http::Response r = route(request);
    context_.metrics.count_request(r.route, r.status);
    if (context_.log) {
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        char buf[64];
        std::snprintf(buf, sizeof buf, "%d %.1fms", r.status, ms);
        std::string target = request.target.substr(0, 200);
        for (char& ch : target)
            if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
        context_.log(now_rfc3339() + " " + request.remote + " " + request.method.substr(0, 16) + " " +
                     target + " " + buf);
    }
    return r;
}

}  // namespace gmdem::server::api
