#include "engine/io/parameter_resolution.hpp"

#include <fstream>
#include <regex>
#include <stdexcept>

#include "engine/io/job_runner.hpp"

namespace gmdem::io {

namespace {

using nlohmann::json;

bool valid_set_name(const std::string& name) {
    static const std::regex re("^[a-z0-9][a-z0-9._-]{0,63}$");
    return std::regex_match(name, re);
}

}  // namespace

ParameterSetLookup directory_parameter_sets(const std::filesystem::path& dir,
                                            const SchemaRegistry* registry) {
    return [dir, registry](const std::string& name,
                           std::optional<int> revision) -> std::optional<ParameterSetRevision> {
        if (!valid_set_name(name)) return std::nullopt;  // never build a path from a bad name
        const std::filesystem::path path = dir / (name + ".json");
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
        if (revision && *revision != 1) return std::nullopt;
        std::ifstream in(path, std::ios::binary);
        if (!in) throw std::runtime_error("parameter set file " + path.string() + ": cannot be opened");
        json doc;
        try {
            doc = json::parse(in);
        } catch (const json::exception& e) {
            throw std::runtime_error("parameter set file " + path.string() + ": invalid JSON: " + e.what());
        }
        if (registry && registry->has("parameter-set")) {
            const auto errors = registry->validate("parameter-set", doc);
            if (!errors.empty())
                throw std::runtime_error("parameter set file " + path.string() + ": " +
                                         format_error(errors.front()));
        }
        if (!doc.is_object() || !doc.contains("parameters") || !doc["parameters"].is_object())
            throw std::runtime_error("parameter set file " + path.string() + ": no \"parameters\" object");
        if (doc.contains("name") && doc["name"] != name)
            throw std::runtime_error("parameter set file " + path.string() + ": \"name\" is " +
                                     doc["name"].dump() + ", not the file's name '" + name + "'");
        return ParameterSetRevision{doc["parameters"], 1};
    };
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
        const std::string name = by_name ? member.get<std::string>() : member["set"].get<std::string>();
        std::optional<int> revision;
        if (!by_name && member.contains("revision")) {
            if (!member["revision"].is_number_integer() || member["revision"].get<long long>() < 1)
                return fail("/parameters/revision", "must be an integer >= 1");
            revision = member["revision"].get<int>();
        }
        std::optional<ParameterSetRevision> found;
        try {
            found = lookup(name, revision);
        } catch (const std::exception& e) {
            return fail(pointer, std::string("parameter set '") + name + "' cannot be read: " + e.what());
        }
        if (!found) {
            if (revision) {
                std::optional<ParameterSetRevision> latest;
                try {
                    latest = lookup(name, std::nullopt);
                } catch (const std::exception&) {
                }
                if (latest)
                    return fail("/parameters/revision",
                                "parameter set '" + name + "' has no revision " + std::to_string(*revision) +
                                    " (latest: " + std::to_string(latest->revision) + ")");
            }
            return fail(pointer, "unknown parameter set '" + name + "'");
        }
        base = found->parameters;
        resolved_from = {{"set", name}, {"revision", found->revision}};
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
