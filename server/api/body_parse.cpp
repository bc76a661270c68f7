#include "server/api/body_parse.hpp"

#include "server/http/problem.hpp"

namespace gmdem::server::api {

std::optional<nlohmann::json> parse_json_body(const http::Request& req, http::Response& error_out) {
    try {
        return nlohmann::json::parse(req.body);
    } catch (const nlohmann::json::parse_error& e) {
        error_out = http::problem(400, "malformed-json", "Malformed JSON",
                                  "the request body is not valid JSON (byte " + std::to_string(e.byte) + ")");
        return std::nullopt;
    }
}

}  // namespace gmdem::server::api
