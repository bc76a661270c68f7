// Parameter sets as a revisioned resource: POST /v1/parameter-sets {name, description?, source?,
// parameters} always adds a revision; the table keeps the description and the parameters.
#include "engine/io/parameter_resolution.hpp"
#include "server/revisioned/revisioned_resource.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {

using nlohmann::json;

const RevisionedResource& parameter_sets_resource() {
    using Type = StoredColumn::Type;
    static const RevisionedResource resource{
        io::parameter_set_documents(),
        "parameter-sets",
        "parameter_sets",
        "parameter_sets",
        {{"description", Type::kText}, {"parameters_json", Type::kJson}},
        [](const json& body) {
            return json{{"description", body.value("description", "")},
                        {"parameters_json", body["parameters"]}};
        },
        "parameters_json",
        false,
        [](const DocumentRecord& r, bool) {
            return json{{"name", r.name},
                        {"revision", r.revision},
                        {"description", r.columns.at("description")},
                        {"parameters", r.columns.at("parameters_json")},
                        {"created_at", r.created_at}};
        },
    };
    return resource;
}

namespace {
ParameterSetRecord typed(const DocumentRecord& r) {
    return {r.name, r.revision, r.columns.at("description").get<std::string>(),
            r.columns.at("parameters_json"), r.created_at};
}
json body_of(const std::string& name, const std::string& description, const json& parameters) {
    return {{"name", name}, {"description", description}, {"parameters", parameters}};
}
}  // namespace

ParameterSetRecord Store::put_parameter_set(const std::string& name, const std::string& description,
                                            const json& parameters) {
    return typed(
        put_document(parameter_sets_resource(), name, body_of(name, description, parameters)).record);
}

bool Store::seed_parameter_set(const std::string& name, const std::string& description,
                               const json& parameters) {
    return seed_document(parameter_sets_resource(), name, body_of(name, description, parameters));
}

std::optional<ParameterSetRecord> Store::get_parameter_set(const std::string& name, int revision) {
    auto r = get_document(parameter_sets_resource(), name, revision);
    if (!r) return std::nullopt;
    return typed(*r);
}

std::vector<ParameterSetRecord> Store::list_parameter_sets() {
    std::vector<ParameterSetRecord> out;
    for (const auto& r : list_documents(parameter_sets_resource())) out.push_back(typed(r));
    return out;
}

}  // namespace gmdem::server
