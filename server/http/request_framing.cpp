#include "server/http/request_framing.hpp"

#include <strings.h>

#include <string>

#include "server/http/problem.hpp"

namespace gmdem::server::http {

namespace {
std::string trimmed(std::string_view s) {
    std::size_t b = 0, e = s.size();
    while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
    return std::string(s.substr(b, e - b));
}
}  // namespace

std::optional<Response> check_request_framing(const BeastRequest& request) {
    int fields = 0;
    std::string value;
    for (const auto& f : request) {
        if (f.name() != boost::beast::http::field::transfer_encoding) continue;
        ++fields;
        value = trimmed(std::string_view(f.value().data(), f.value().size()));
    }
    if (fields == 0) return std::nullopt;
    if (fields == 1 && strcasecmp(value.c_str(), "chunked") == 0 && request.version() >= 11)
        return std::nullopt;
    return problem(400, "bad-transfer-encoding", "Unsupported transfer coding",
                   "Transfer-Encoding must be a single 'chunked' (HTTP/1.1) or absent; got '" +
                       value.substr(0, 100) + "'" +
                       (fields > 1 ? " in " + std::to_string(fields) + " fields" : "") +
                       ". The connection is closed");
}

}  // namespace gmdem::server::http
