#pragma once
// First start: every schemas/datasets/NAME.json becomes revision 1 of its dataset (if the name has none).
#include <filesystem>

#include "server/jobs/job_validation.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {
// Returns how many datasets it wrote; a file that is not a valid dataset (schema and semantic checks) or
// whose "name" is not its file name is skipped with a message on stderr.
int seed_datasets(Store& store, const JobValidator& validator, const std::filesystem::path& dir);
}  // namespace gmdem::server
