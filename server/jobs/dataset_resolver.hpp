#pragma once
// Turns a job's "dataset" member (a dataset name, {name, revision?}, a whole dataset, or {inline: {...}})
// into {"inline": {...dataset...}, "resolved_from": {"name", "revision"}} reading named datasets from the
// store (engine/io/dataset_resolution.hpp does the work; this file gives it the store as its lookup).
// jobs_create calls resolve_job_dataset for every job whose body has a "dataset" member, whatever its kind,
// and stores the result with the job (JobRecord::resolved_dataset); the job's run function then finds the
// resolved form in job["dataset"] (JobLifecycle::engine_job), so the exact revision is recorded.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/dataset_resolution.hpp"
#include "engine/io/schema_validator.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {

// The store as a dataset lookup (name, revision or latest).
gmdem::io::DatasetLookup store_dataset_lookup(Store& store);

// member: the job's "dataset" value. Errors point into the job body ("/dataset", "/dataset/revision",
// "/dataset/tests/2/id"); an unknown name is a 422 naming /dataset (or /dataset/name).
gmdem::io::DatasetResolution resolve_dataset(const nlohmann::json& member, Store& store,
                                             const gmdem::io::SchemaRegistry* registry);

// The job with "dataset" replaced by its resolved form (unchanged when it has no "dataset"); errors as above.
struct ResolvedJobDataset {
    nlohmann::json job;
    std::vector<gmdem::io::ValidationError> errors;
};
ResolvedJobDataset resolve_job_dataset(const nlohmann::json& job, Store& store,
                                       const gmdem::io::SchemaRegistry* registry);

}  // namespace gmdem::server
