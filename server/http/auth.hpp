#pragma once
// Optional bearer token (--token-file). When set, every route but /v1/health needs
// "Authorization: Bearer <token>"; the comparison takes the same time wherever the strings differ.
#include <optional>
#include <string>

#include "server/http/message.hpp"

namespace gmdem::server::http {

bool constant_time_equal(const std::string& a, const std::string& b);
// nullopt: the request may proceed; otherwise the 401 to send.
std::optional<Response> check_bearer_token(const Request& request, const std::string& token);
// Reads the token file: its first line, surrounding whitespace trimmed; throws if empty or unreadable.
std::string read_token_file(const std::string& path);

}  // namespace gmdem::server::http
