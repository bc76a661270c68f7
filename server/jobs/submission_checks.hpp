#pragma once
// What can be checked when a job is submitted beyond its schema and the engine's per-job checks, so that a
// job accepted with 201 does not fail later for a reason its body already showed:
//   sweep: the number of children a grid expands to (the product of its axes) is within the limit;
//   discrepancy: the "tensile" / "puncture" blocks (and fit_*) are completed from the defaults
//   (engine/analysis/discrepancy.hpp), and the child job each one makes is checked like a submitted job.
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/schema_validator.hpp"
#include "server/jobs/job_validation.hpp"

namespace gmdem::server {

// job: schema-valid. May complete it in place (what is then stored and run). Empty result: it can run.
std::vector<gmdem::io::ValidationError> complete_and_check_at_submission(nlohmann::json& job,
                                                                         const JobValidator& validator);

}  // namespace gmdem::server
