#pragma once
// First start: every schemas/parameter-sets/NAME.json becomes revision 1 of its set (if the name has none).
#include <filesystem>

#include "server/jobs/job_validation.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {
// Returns how many sets it wrote; a file that does not validate is skipped with a message on stderr.
int seed_parameter_sets(Store& store, const JobValidator& validator, const std::filesystem::path& dir);
}  // namespace gmdem::server
