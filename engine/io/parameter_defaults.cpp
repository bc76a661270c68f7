// Defaults for omitted micro-parameters: the shared parameters' declared defaults
// (engine/core/shared_parameters.cpp). A law's own parameters are recorded only where given, so a resolved
// set of the paper's law names nothing of the extensions and an analysis can tell an omitted reference
// condition from a given one (engine/analysis/model_extension.cpp).
#include <variant>

#include "engine/core/parameter_declaration.hpp"
#include "engine/io/job_runner.hpp"

namespace gmdem::io {

nlohmann::json complete_parameters(const nlohmann::json& parameters) {
    nlohmann::json out = nlohmann::json::object();
    for (const ParameterDeclaration& d : shared_parameters())
        if (d.default_value) std::visit([&](const auto& v) { out[d.name] = v; }, *d.default_value);
    for (const auto& [key, value] : parameters.items()) out[key] = value;
    return out;
}

}  // namespace gmdem::io
