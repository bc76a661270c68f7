#include "server/api/request_handler.hpp"

#include <chrono>
#include <cstdio>

#include "server/api/handlers.hpp"
#include "server/http/auth.hpp"
#include "server/http/problem.hpp"
#include "server/util/clock.hpp"

namespace gmdem::server::api {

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
    if (auto denied = http::check_bearer_token(request, context_.token)) {
        denied->route = "unauthorized";
        return *denied;
    }
    try {
        return router_.dispatch(request);
    } catch (const std::exception& e) {
        auto r = http::problem(500, "internal-error", "Internal server error", e.what());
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
