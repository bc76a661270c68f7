#pragma once
// Resolves a job's "parameters" member (a set name | {set, revision?, overrides?} | {inline: {...}})
// into the form run_job needs: {"inline": {...complete parameters...}, "resolved_from": {"set": NAME,
// "revision": K, "overrides": {...}?}} ("resolved_from" absent for inline parameters). Sets come from a
// lookup: the offline CLI reads schemas/parameter-sets/NAME.json (revision 1), the server its store.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/schema_validator.hpp"

namespace gmdem::io {

struct ParameterSetRevision {
    nlohmann::json parameters;  // the set's "parameters" object (as stored; defaults not yet filled)
    int revision = 1;
};

// name, revision (nullopt = latest) -> the revision, or nullopt when the set or that revision is absent.
// May throw std::runtime_error for a store that cannot be read (a broken file names itself).
using ParameterSetLookup =
    std::function<std::optional<ParameterSetRevision>(const std::string& name, std::optional<int> revision)>;

// Sets stored as DIR/NAME.json, each a parameter-set document holding revision 1. When registry is
// given, each file read is validated against "parameter-set" (a bad file throws std::runtime_error
// naming it and the first error) and its "name" must equal NAME.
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
