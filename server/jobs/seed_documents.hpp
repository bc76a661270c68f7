#pragma once
// First start: every schemas/PATH/NAME.json of a revisioned resource becomes revision 1 of NAME (if the
// name has none yet).
#include <filesystem>

#include "server/jobs/job_validation.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {

// Returns how many documents it wrote; a file that is not valid (the resource's checks) or whose "name" is
// not its file name is skipped with a message on stderr. Nothing when the schemas lack the resource's
// schema (a schema folder from before the resource existed).
int seed_documents(Store& store, const JobValidator& validator, const RevisionedResource& resource,
                   const std::filesystem::path& dir);

inline int seed_parameter_sets(Store& store, const JobValidator& validator,
                               const std::filesystem::path& dir) {
    return seed_documents(store, validator, parameter_sets_resource(), dir);
}
inline int seed_datasets(Store& store, const JobValidator& validator, const std::filesystem::path& dir) {
    return seed_documents(store, validator, datasets_resource(), dir);
}

}  // namespace gmdem::server
