#include "server/api/body_parse.hpp"

#include "server/http/bounded_json.hpp"
#include "server/http/content_type.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

std::optional<nlohmann::json> parse_json_body(const http::Request& req, http::Response& error_out) {
    using Error = http::BoundedJsonParse::Error;
    if (auto refused = http::check_json_content_type(req)) {
        error_out = std::move(*refused);
        return std::nullopt;
    }
    auto parsed = http::parse_bounded_json(req.body, http::kMaxBodyDepth);
    if (parsed.value) return std::move(parsed.value);
    const std::string at = " (byte " + std::to_string(parsed.byte) + ")";
    switch (parsed.error) {
        case Error::TooDeep:
            error_out = http::problem_at(
                400, "too-deep", "JSON nested too deeply",
                "the request body nests arrays and objects deeper than " +
                    std::to_string(http::kMaxBodyDepth) + " levels" + at,
                parsed.pointer,
                "nesting limit of " + std::to_string(http::kMaxBodyDepth) + " levels reached here");
            break;
        case Error::NumberOverflow:
            error_out = http::problem_at(400, "number-out-of-range", "Number out of range",
                                         "the number " + parsed.token + " is too large for a double" + at,
                                         parsed.pointer, "number too large: " + parsed.token);
            break;
        default:
            error_out = http::problem_at(400, "malformed-json", "Malformed JSON",
                                         "the request body is not valid JSON" + at, parsed.pointer,
                                         "parsing stopped here");
    }
    return std::nullopt;
}

}  // namespace gmdem::server::api
