#pragma once
// Parses a JSON request body with the nesting limit (server/http/bounded_json.hpp); on failure fills the
// problem to answer: 415 for a body that is not declared JSON, else 400 naming the byte where parsing stopped
// and, where known, the pointer of the value.
#include <optional>

#include <nlohmann/json.hpp>

#include "server/http/message.hpp"

namespace gmdem::server::api {
std::optional<nlohmann::json> parse_json_body(const http::Request& req, http::Response& error_out);
}
