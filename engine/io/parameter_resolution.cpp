#include "engine/io/parameter_resolution.hpp"

#include "engine/io/job_runner.hpp"

namespace gmdem::io {

using nlohmann::json;

const DocumentKind& parameter_set_documents() {
    static const DocumentKind kind{"parameter set", "parameter-set", nullptr, "parameters"};
    return kind;
}

ParameterSetLookup directory_parameter_sets(const std::filesystem::path& dir,
                                            const SchemaRegistry* registry) {
    return directory_documents(dir, parameter_set_documents(), registry);
}

ParameterResolution resolve_parameters(const json& member, const ParameterSetLookup& lookup,
                                       const SchemaRegistry* registry) {
    ParameterResolution out;
    auto fail = [&](std::string pointer, std::string message) {
        out.errors.push_back({std::move(pointer), std::move(message)});
        return out;
    };

    json base;                // parameters before defaults
    json overrides;           // null when none
    json resolved_from;       // null for inline
    std::string set_pointer;  // where to point for errors of the stored set's own values

    if (member.is_string() || (member.is_object() && member.contains("set") && !member.contains("inline"))) {
        const bool by_name = member.is_string();
        const std::string pointer = by_name ? "/parameters" : "/parameters/set";
        if (!by_name && !member["set"].is_string()) return fail(pointer, "must be a string");
        RevisionReference reference{by_name ? member.get<std::string>() : member["set"].get<std::string>(),
                                    std::nullopt, pointer, "/parameters/revision"};
        if (!by_name && member.contains("revision")) {
            reference.revision = revision_number(member["revision"]);
            if (!reference.revision) return fail(reference.revision_pointer, "must be an integer >= 1");
        }
        const auto found = find_revision(parameter_set_documents(), lookup, reference, out.errors);
        if (!found) return out;
        base = found->document;
        resolved_from = {{"set", reference.name}, {"revision", found->revision}};
        set_pointer = pointer;
        if (!by_name && member.contains("overrides")) {
            overrides = member["overrides"];
            if (!overrides.is_object()) return fail("/parameters/overrides", "must be an object");
            resolved_from["overrides"] = overrides;
            for (const auto& [key, value] : overrides.items()) base[key] = value;
        }
    } else if (member.is_object() && member.contains("inline")) {
        if (!member["inline"].is_object()) return fail("/parameters/inline", "must be an object");
        base = member["inline"];
        if (member.contains("resolved_from")) resolved_from = member["resolved_from"];
        set_pointer = "/parameters/inline";
    } else {
        return fail("/parameters",
                    "must be a parameter set name, {\"set\": NAME, \"revision\"?: K, \"overrides\"?: {...}} "
                    "or {\"inline\": {...}}");
    }

    json complete = complete_parameters(base);
    if (registry && registry->has("parameters")) {
        for (const auto& e : registry->validate("parameters", complete)) {
            // e.pointer is "/KEY[/...]": point at the override that set KEY, else at the set / inline value.
            std::string key = e.pointer.substr(e.pointer.empty() ? 0 : 1);
            key = key.substr(0, key.find('/'));
            if (!overrides.is_null() && overrides.contains(key))
                out.errors.push_back({"/parameters/overrides" + e.pointer, e.message});
            else if (set_pointer == "/parameters/inline")
                out.errors.push_back({"/parameters/inline" + e.pointer, e.message});
            else
                out.errors.push_back(
                    {set_pointer, "parameter set '" + resolved_from["set"].get<std::string>() +
                                      "' revision " + std::to_string(resolved_from["revision"].get<int>()) +
                                      ": " + format_error(e)});
        }
        if (!out.errors.empty()) return out;
    }
    out.parameters = {{"inline", std::move(complete)}};
    if (!resolved_from.is_null()) out.parameters["resolved_from"] = std::move(resolved_from);
    return out;
}

JobResolution resolve_job_parameters(const json& job, const ParameterSetLookup& lookup,
                                     const SchemaRegistry* registry) {
    JobResolution out;
    out.job = job;
    if (!job.is_object() || !job.contains("parameters")) {
        out.errors.push_back({"/parameters", "required key is missing"});
        return out;
    }
    auto r = resolve_parameters(job["parameters"], lookup, registry);
    out.errors = std::move(r.errors);
    if (out.errors.empty()) out.job["parameters"] = std::move(r.parameters);
    return out;
}

}  // namespace gmdem::io
