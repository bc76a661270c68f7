#pragma once
// Resolves a job's "parameters" member (a set name | {set, revision?, overrides?} | {inline: {...}})
// into the form run_job needs: {"inline": {...complete parameters...}, "resolved_from": {"set": NAME,
// "revision": K, "overrides": {...}?}} ("resolved_from" absent for inline parameters). Sets come from a
// lookup (engine/io/revisioned_documents.hpp): the offline CLI reads schemas/parameter-sets/NAME.json
// (revision 1), the server its store.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/revisioned_documents.hpp"
#include "engine/io/schema_validator.hpp"

namespace gmdem::io {

// Parameter sets as revisioned documents: schema "parameter-set"; a job reads the set's "parameters".
const DocumentKind& parameter_set_documents();

// The set's "parameters" object (as stored; defaults not yet filled) and its revision.
using ParameterSetRevision = DocumentRevision;
using ParameterSetLookup = RevisionLookup;

// Sets stored as DIR/NAME.json (directory_documents of parameter_set_documents()).
ParameterSetLookup directory_parameter_sets(const std::filesystem::path& dir,
                                            const SchemaRegistry* registry = nullptr);

struct ParameterResolution {
    nlohmann::json parameters;            // resolved form (valid only when errors is empty)
    std::vector<ValidationError> errors;  // pointers relative to the job ("/parameters/set: ...")
};

// parameters_member: the job's "parameters" value. With a registry the completed set is validated
// against "parameters" (errors point at the override or inline key at fault).
ParameterResolution resolve_parameters(const nlohmann::json& parameters_member,
                                       const ParameterSetLookup& lookup,
                                       const SchemaRegistry* registry = nullptr);

struct JobResolution {
    nlohmann::json job;  // the job with "parameters" resolved
    std::vector<ValidationError> errors;
};
JobResolution resolve_job_parameters(const nlohmann::json& job, const ParameterSetLookup& lookup,
                                     const SchemaRegistry* registry = nullptr);

}  // namespace gmdem::io
