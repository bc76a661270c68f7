#pragma once
// Parses a JSON request body; on failure fills the 400 problem naming the byte where parsing stopped.
#include <optional>

#include <nlohmann/json.hpp>

#include "server/http/message.hpp"

namespace gmdem::server::api {
std::optional<nlohmann::json> parse_json_body(const http::Request& req, http::Response& error_out);
}
