#pragma once
// Random identifiers: job ids (UUID version 4 text form) and short hashes of request bodies.
#include <string>
#include <string_view>

namespace gmdem::server {
std::string new_job_id();
// FNV-1a 64-bit of the bytes, as 16 hex digits (idempotency: is this the same body as before?).
std::string fnv1a64_hex(std::string_view bytes);
// A job id is 36 characters of [0-9a-f-]; anything else cannot name a job (or a folder).
bool looks_like_job_id(std::string_view s);
}  // namespace gmdem::server
