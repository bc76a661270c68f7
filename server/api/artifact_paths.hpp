#pragma once
// The only way a request reaches the file system: a job id (checked) and an artifact name matching
// ^[A-Za-z0-9._-]+$ (not "." or "..", not a temporary "*.tmp" still being written), resolved inside
// DATA_DIR/artifacts/JOB_ID and nowhere else.
#include <filesystem>
#include <optional>
#include <string>

namespace gmdem::server::api {

bool valid_artifact_name(const std::string& name);
std::filesystem::path job_artifact_dir(const std::filesystem::path& root, const std::string& job_id);
// The regular file (no symlink) for name inside the job's folder, or nullopt.
std::optional<std::filesystem::path> artifact_file(const std::filesystem::path& root,
                                                   const std::string& job_id, const std::string& name);
std::string artifact_content_type(const std::string& name);

}  // namespace gmdem::server::api
