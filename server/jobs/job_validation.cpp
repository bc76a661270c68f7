#include "server/jobs/job_validation.hpp"

#include "engine/io/semantic_checks.hpp"

namespace gmdem::server {

JobValidator::JobValidator(const std::filesystem::path& schema_dir, std::size_t max_particles)
    : registry_(gmdem::io::SchemaRegistry::load(schema_dir)), max_particles_(max_particles) {}

std::vector<gmdem::io::ValidationError> JobValidator::validate(const std::string& schema_name,
                                                               const nlohmann::json& doc) const {
    return registry_.validate(schema_name, doc);
}

std::vector<gmdem::io::ValidationError> JobValidator::check_job(const nlohmann::json& job) const {
    auto errors = registry_.validate("job", job);
    if (!errors.empty()) return errors;
    gmdem::io::JobLimits limits;
    limits.max_particles = max_particles_;
    return gmdem::io::semantic_check_job(job, limits);
}

}  // namespace gmdem::server
