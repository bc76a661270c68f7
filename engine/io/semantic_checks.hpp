#pragma once
// Checks of a job that a JSON Schema cannot express (cross-field constraints, size limits). Run after
// schema validation (SchemaRegistry::validate) on a schema-valid job; each error names the field.
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/schema_validator.hpp"

namespace gmdem::io {

struct JobLimits {
    std::size_t max_particles = 2'000'000;  // estimated sphere count above which a job is refused
};

// Empty result: the job passes. Checks: shape/kind mismatch, estimated sphere count over the limit,
// rectangle-only keys on another shape, grip zones longer than the strip, spheres too large for the
// narrow section, a puncture probe not narrower than the opening, an opening not smaller than the disc,
// a chamfer wider than the probe radius, snapshots beyond max_strain / max_displacement_mm, a stop
// fraction outside [0, 1), FIRE increments out of order (min <= increment <= elastic), adaptive_speed with
// method 'fire'.
std::vector<ValidationError> semantic_check_job(const nlohmann::json& job, const JobLimits& limits);

// The estimated sphere count of a job's specimen (what the limit is checked against); 0 for a kind
// without a specimen.
std::size_t estimate_job_particles(const nlohmann::json& job);

}  // namespace gmdem::io
