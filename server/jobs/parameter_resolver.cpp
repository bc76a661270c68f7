#include "server/jobs/parameter_resolver.hpp"

#include "server/jobs/revision_lookup.hpp"

namespace gmdem::server {

using nlohmann::json;

gmdem::io::ParameterSetLookup store_parameter_set_lookup(Store& store) {
    return store_revision_lookup(store, parameter_sets_resource());
}

ResolvedParameters resolve_parameters(const json& spec, Store& store,
                                      const gmdem::io::SchemaRegistry* registry) {
    auto lookup = store_parameter_set_lookup(store);
    ResolvedParameters r;
    auto resolution = gmdem::io::resolve_parameters(spec, lookup, registry);
    if (!resolution.errors.empty()) {
        r.errors = std::move(resolution.errors);
        return r;
    }
    r.parameters = resolution.parameters.at("inline");
    if (const auto from = resolution.parameters.find("resolved_from"); from != resolution.parameters.end()) {
        r.set = from->value("set", "");
        r.revision = from->value("revision", 0);
    }
    return r;
}

}  // namespace gmdem::server
