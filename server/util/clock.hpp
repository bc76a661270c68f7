#pragma once
// Wall-clock timestamps as RFC 3339 UTC strings, e.g. "2024-05-01T12:00:00.123Z".
#include <chrono>
#include <string>

namespace gmdem::server {
std::string to_rfc3339(std::chrono::system_clock::time_point t);
std::string now_rfc3339();
// Inverse of to_rfc3339; returns false on a malformed string.
bool parse_rfc3339(const std::string& s, std::chrono::system_clock::time_point& out);
}  // namespace gmdem::server
