#pragma once
// JSON text -> nlohmann::json without recursion and with a nesting limit: a SAX builder that refuses to open
// a container deeper than max_depth, so that no later step (dump, validation, destruction) can recurse
// deeper than that. Errors say where: the byte offset and, where the parser had reached a value, its RFC 6901
// pointer.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace gmdem::server::http {

// Request bodies: a job nests about 6 levels, an inline dataset about 8; 64 leaves room for any real body.
inline constexpr std::size_t kMaxBodyDepth = 64;

struct BoundedJsonParse {
    enum class Error { None, Syntax, TooDeep, NumberOverflow };
    std::optional<nlohmann::json> value;  // set when error == None
    Error error = Error::None;
    std::size_t byte = 0;  // where parsing stopped (0-based)
    std::string pointer;   // the value being read when it stopped ("" = the document; cut at 200 bytes)
    std::string token;     // the offending token as read (NumberOverflow: the number's text)
};

BoundedJsonParse parse_bounded_json(std::string_view text, std::size_t max_depth);

}  // namespace gmdem::server::http
