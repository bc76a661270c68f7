#pragma once
// Resolves a job's "dataset" member into the form an analysis reads: {"inline": {...dataset...},
// "resolved_from": {"name": NAME, "revision": K}} ("resolved_from" absent for an inline dataset). The
// member may be a dataset name (latest revision), {"name": NAME, "revision": K?}, a whole dataset document
// (an object with "tests") or an already resolved {"inline": {...}, "resolved_from"?: ...}. Named datasets
// come from a lookup (engine/io/revisioned_documents.hpp): the offline CLI reads schemas/datasets/NAME.json
// (revision 1), gmdemd its store. Inline datasets are checked with check_dataset.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/revisioned_documents.hpp"
#include "engine/io/schema_validator.hpp"

namespace gmdem::io {

// Datasets as revisioned documents: schema "dataset" and check_dataset; a job reads the whole document.
const DocumentKind& dataset_documents();

using DatasetRevision = DocumentRevision;  // the dataset document as stored
using DatasetLookup = RevisionLookup;

// Datasets stored as DIR/NAME.json (directory_documents of dataset_documents()).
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
