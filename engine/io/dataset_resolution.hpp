#pragma once
// Resolves a job's "dataset" member into the form an analysis reads: {"inline": {...dataset...},
// "resolved_from": {"name": NAME, "revision": K}} ("resolved_from" absent for an inline dataset). The
// member may be a dataset name (latest revision), {"name": NAME, "revision": K?}, a whole dataset document
// (an object with "tests") or an already resolved {"inline": {...}, "resolved_from"?: ...}. Named datasets
// come from a lookup: the offline CLI reads schemas/datasets/NAME.json (revision 1), gmdemd its store
// (server/jobs/dataset_resolver.hpp). Inline datasets are checked with check_dataset.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/schema_validator.hpp"

namespace gmdem::io {

struct DatasetRevision {
    nlohmann::json document;  // the dataset document as stored
    int revision = 1;
};

// name, revision (nullopt = latest) -> the revision, or nullopt when the dataset or that revision is absent.
using DatasetLookup =
    std::function<std::optional<DatasetRevision>(const std::string& name, std::optional<int> revision)>;

// Datasets stored as DIR/NAME.json, each holding revision 1. With a registry each file read is checked
// (check_dataset; a bad file throws std::runtime_error naming it and its first error) and its "name" must
// equal NAME.
DatasetLookup directory_datasets(const std::filesystem::path& dir, const SchemaRegistry* registry = nullptr);

struct DatasetResolution {
    nlohmann::json dataset;               // the resolved form (valid only when errors is empty)
    std::vector<ValidationError> errors;  // pointers relative to the job ("/dataset/revision: ...")
};

// member: the job's "dataset" value; pointer: where it sits in the job ("/dataset"). With a registry an
// inline dataset is checked (check_dataset) and its errors point into it ("/dataset/tests/1/id").
DatasetResolution resolve_dataset(const nlohmann::json& member, const DatasetLookup& lookup,
                                  const SchemaRegistry* registry = nullptr,
                                  const std::string& pointer = "/dataset");

}  // namespace gmdem::io
