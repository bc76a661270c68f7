#pragma once
// Validation of a measured dataset (schemas/dataset.schema.json): the schema, then the checks a schema
// cannot express. Shared by gmdemd (POST /v1/datasets, datasets named or inlined by a job) and the
// offline CLI. Each error is one {pointer, message}, the pointer into the dataset document.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/schema_validator.hpp"

namespace gmdem::io {

// The curve columns a test kind must have, in order: tensile {"strain", "force_per_width_kN_per_m"},
// puncture {"displacement_mm", "force_N"}; empty for another kind.
std::vector<std::string> dataset_curve_columns(const std::string& test_kind);

// The summary keys a test kind may report (tensile: yield_strength_kN_per_m, elongation_at_yield,
// break_strength_kN_per_m, elongation_at_break, secant_modulus_MPa, initial_modulus_MPa; puncture:
// puncture_resistance_N, displacement_at_peak_mm).
const std::vector<std::string>& dataset_summary_keys(const std::string& test_kind);

// Checks of a schema-valid dataset: test ids unique (the error points at the second use), a curve, a
// summary or both on every test, curve columns those of the test's kind, summary keys of the test's
// kind, every curve number finite. Empty result: the dataset passes.
std::vector<ValidationError> semantic_check_dataset(const nlohmann::json& dataset);

// Schema "dataset", then semantic_check_dataset (both always, a pointer the schema faults not repeated).
// Empty result: valid.
// Throws std::invalid_argument when the registry has no "dataset" schema.
std::vector<ValidationError> check_dataset(const nlohmann::json& dataset, const SchemaRegistry& registry);

// Every error with prefix (a JSON pointer, e.g. "/dataset") put in front of its pointer.
std::vector<ValidationError> prefix_pointers(std::vector<ValidationError> errors, const std::string& prefix);

}  // namespace gmdem::io
