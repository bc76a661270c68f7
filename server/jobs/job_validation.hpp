#pragma once
// Checks a request body before anything is stored: the JSON Schemas in schemas/ (the same ones the
// offline `gmdem validate` uses), then the semantic checks a schema cannot express.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/schema_validator.hpp"

namespace gmdem::server {

class JobValidator {
  public:
    JobValidator(const std::filesystem::path& schema_dir, std::size_t max_particles);
    // Schema errors of doc against schemas/<schema_name>.schema.json.
    std::vector<gmdem::io::ValidationError> validate(const std::string& schema_name,
                                                     const nlohmann::json& doc) const;
    // A job body: schema "job" (dispatching on kind), then the engine's semantic checks.
    std::vector<gmdem::io::ValidationError> check_job(const nlohmann::json& job) const;
    const std::filesystem::path& schema_dir() const { return registry_.dir(); }
    std::size_t max_particles() const { return max_particles_; }
    const gmdem::io::SchemaRegistry& registry() const { return registry_; }

  private:
    gmdem::io::SchemaRegistry registry_;
    std::size_t max_particles_;
};

}  // namespace gmdem::server
