#pragma once
// Whether an error means the disk is full: callers answer 507 or keep a finished job to record later,
// rather than treating it as a failure of the request or the job.
#include <exception>

namespace gmdem::server {

// SQLite's "database or disk is full", an I/O error with ENOSPC or EDQUOT, or a std::system_error
// (std::filesystem::filesystem_error included) with one of those codes.
bool is_storage_full(const std::exception& e);

}  // namespace gmdem::server
