#pragma once
// Turns a child job as a sweep or calibration builds it (parameters may still name a set, with overrides)
// into the resolved job a ChildRunner takes: schema validation against "job", the semantic checks, then
// parameter resolution. Offline the sets come from schemas/parameter-sets/; the server passes its store.
#include <functional>

#include <nlohmann/json.hpp>

#include "engine/io/parameter_resolution.hpp"
#include "engine/io/schema_validator.hpp"
#include "engine/io/semantic_checks.hpp"

namespace gmdem::analysis {

// Returns the child with "parameters" resolved to {"inline": {...}}; throws io::JobError whose what() lists
// every error as "POINTER: message" joined by "; " ("child job is invalid: /specimen/width_mm: ...").
using ChildPreparer = std::function<nlohmann::json(const nlohmann::json& job)>;

// registry may be null (then only resolution runs, without the parameters schema check); the registry must
// outlive the preparer.
ChildPreparer make_child_preparer(const io::SchemaRegistry* registry, io::ParameterSetLookup lookup,
                                  io::JobLimits limits = {});

}  // namespace gmdem::analysis
