#pragma once
// Request bodies are JSON and say so: application/json or application/*+json, UTF-8 (RFC 8259). A form or
// text/plain body, what an HTML form or a "simple" cross-site fetch can send without a preflight, is refused
// with 415 rather than read as JSON.
#include <optional>
#include <string_view>

#include "server/http/message.hpp"

namespace gmdem::server::http {

bool is_json_media_type(std::string_view content_type);
// The 415 to answer when the request has a body (or declares one) that is not JSON; nullopt otherwise.
std::optional<Response> check_json_content_type(const Request& request);

}  // namespace gmdem::server::http
