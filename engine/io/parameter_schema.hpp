#pragma once
// The JSON Schema text of the declared micro-parameters (engine/core/parameter_declaration.hpp): what
// schemas/parameters.schema.json and parameter_overrides in schemas/job-common.schema.json must hold.
// The schemas stay static files (gmdemd, the CLI and the Python client read them from disk);
// tests/unit/parameter_declarations_test.cpp compares them with this and prints what differs.
#include <nlohmann/json.hpp>

#include "engine/core/parameter_declaration.hpp"

namespace gmdem::io {

// One entry of parameters.schema.json's "properties": description, type, enum, bounds, default.
nlohmann::ordered_json parameter_schema_property(const ParameterDeclaration& d);
// parameters.schema.json's "properties" and "required", from parameter_declarations().
nlohmann::ordered_json parameter_schema_properties();
nlohmann::ordered_json parameter_schema_required();
// job-common.schema.json's definitions.parameter_overrides.properties: a $ref per declared parameter.
nlohmann::ordered_json parameter_overrides_properties();

}  // namespace gmdem::io
