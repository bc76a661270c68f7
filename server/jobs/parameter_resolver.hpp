#pragma once
// Turns a job's "parameters" (a set name, {set, revision?, overrides?}, or {inline}) into the complete
// parameter object it runs with, reading sets from the store (engine/io/parameter_resolution.hpp does
// the work; this file gives it the store as its lookup), and records the exact revision.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/parameter_resolution.hpp"
#include "engine/io/schema_validator.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {

struct ResolvedParameters {
    nlohmann::json parameters;                       // complete (defaults filled)
    std::string set;                                 // "" for inline parameters
    int revision = 0;                                // 0 for inline parameters
    std::vector<gmdem::io::ValidationError> errors;  // non-empty: unresolved (pointer into the job body)
};

// The store as a parameter-set lookup (name, revision or latest): what child jobs are prepared against.
gmdem::io::ParameterSetLookup store_parameter_set_lookup(Store& store);

ResolvedParameters resolve_parameters(const nlohmann::json& spec, Store& store,
                                      const gmdem::io::SchemaRegistry* registry);

}  // namespace gmdem::server
