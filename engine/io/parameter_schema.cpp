#include "engine/io/parameter_schema.hpp"

#include <variant>

namespace gmdem::io {

nlohmann::ordered_json parameter_schema_property(const ParameterDeclaration& d) {
    using Type = ParameterDeclaration::Type;
    nlohmann::ordered_json j;
    j["description"] = d.description;
    j["type"] = d.type == Type::Number ? "number" : d.type == Type::Boolean ? "boolean" : "string";
    if (d.type == Type::Choice) j["enum"] = d.choices;
    if (d.type == Type::Number) {
        if (const auto& lo = d.range.lower) j[lo->exclusive ? "exclusiveMinimum" : "minimum"] = lo->value;
        if (const auto& hi = d.range.upper) j[hi->exclusive ? "exclusiveMaximum" : "maximum"] = hi->value;
    }
    if (d.default_value) std::visit([&](const auto& v) { j["default"] = v; }, *d.default_value);
    return j;
}

nlohmann::ordered_json parameter_schema_properties() {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const ParameterDeclaration& d : parameter_declarations()) j[d.name] = parameter_schema_property(d);
    return j;
}

nlohmann::ordered_json parameter_schema_required() {
    nlohmann::ordered_json j = nlohmann::ordered_json::array();
    for (const ParameterDeclaration& d : parameter_declarations())
        if (!d.default_value) j.push_back(d.name);
    return j;
}

nlohmann::ordered_json parameter_overrides_properties() {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const ParameterDeclaration& d : parameter_declarations())
        j[d.name] = {{"$ref", "parameters.schema.json#/properties/" + d.name}};
    return j;
}

}  // namespace gmdem::io
