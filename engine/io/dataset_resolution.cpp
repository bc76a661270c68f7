#include "engine/io/dataset_resolution.hpp"

#include <fstream>
#include <regex>
#include <stdexcept>

#include "engine/io/dataset_checks.hpp"

namespace gmdem::io {

namespace {

using nlohmann::json;

bool valid_dataset_name(const std::string& name) {
    static const std::regex re("^[a-z0-9][a-z0-9._-]{0,63}$");
    return std::regex_match(name, re);
}

}  // namespace

DatasetLookup directory_datasets(const std::filesystem::path& dir, const SchemaRegistry* registry) {
    return [dir, registry](const std::string& name,
                           std::optional<int> revision) -> std::optional<DatasetRevision> {
        if (!valid_dataset_name(name)) return std::nullopt;  // never build a path from a bad name
        const std::filesystem::path path = dir / (name + ".json");
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
        if (revision && *revision != 1) return std::nullopt;
        std::ifstream in(path, std::ios::binary);
        if (!in) throw std::runtime_error("dataset file " + path.string() + ": cannot be opened");
        json doc;
        try {
            doc = json::parse(in);
        } catch (const json::exception& e) {
            throw std::runtime_error("dataset file " + path.string() + ": invalid JSON: " + e.what());
        }
        if (registry && registry->has("dataset")) {
            const auto errors = check_dataset(doc, *registry);
            if (!errors.empty())
                throw std::runtime_error("dataset file " + path.string() + ": " +
                                         format_error(errors.front()));
        }
        if (!doc.is_object() || doc.value("name", std::string()) != name)
            throw std::runtime_error("dataset file " + path.string() + ": \"name\" is not the file's name '" +
                                     name + "'");
        return DatasetRevision{doc, 1};
    };
}

DatasetResolution resolve_dataset(const json& member, const DatasetLookup& lookup,
                                  const SchemaRegistry* registry, const std::string& pointer) {
    DatasetResolution out;
    auto fail = [&](std::string where, std::string message) {
        out.errors.push_back({std::move(where), std::move(message)});
        return out;
    };
    auto check_inline = [&](const json& doc, const std::string& at) {
        if (registry) out.errors = prefix_pointers(check_dataset(doc, *registry), at);
        if (out.errors.empty()) out.dataset = {{"inline", doc}};
        return out;
    };

    std::string name;
    std::optional<int> revision;
    std::string name_pointer = pointer;
    if (member.is_string()) {
        name = member.get<std::string>();
    } else if (member.is_object() && member.contains("inline")) {
        if (!member["inline"].is_object()) return fail(pointer + "/inline", "must be a dataset object");
        for (const auto& [k, v] : member.items())
            if (k != "inline" && k != "resolved_from")
                return fail(pointer + "/" + json_pointer_escape(k), "unknown key");
        check_inline(member["inline"], pointer + "/inline");
        if (out.errors.empty() && member.contains("resolved_from"))
            out.dataset["resolved_from"] = member["resolved_from"];
        return out;
    } else if (member.is_object() && member.contains("tests")) {
        return check_inline(member, pointer);
    } else if (member.is_object()) {
        for (const auto& [k, v] : member.items())
            if (k != "name" && k != "revision")
                return fail(pointer + "/" + json_pointer_escape(k),
                            "unknown key; a dataset reference is {\"name\", \"revision\"?}, an inline "
                            "dataset has \"tests\"");
        if (!member.contains("name")) return fail(pointer + "/name", "required key is missing");
        if (!member["name"].is_string()) return fail(pointer + "/name", "must be a string");
        name = member["name"].get<std::string>();
        name_pointer = pointer + "/name";
        if (member.contains("revision")) {
            const json& r = member["revision"];
            if (!r.is_number_integer() || r.get<long long>() < 1 || r.get<long long>() > 1'000'000'000)
                return fail(pointer + "/revision", "must be an integer >= 1");
            revision = static_cast<int>(r.get<long long>());
        }
    } else {
        return fail(pointer, "must be a dataset name, {\"name\", \"revision\"?} or a dataset object");
    }

    if (!valid_dataset_name(name))
        return fail(name_pointer, "must match the pattern ^[a-z0-9][a-z0-9._-]{0,63}$");
    std::optional<DatasetRevision> found;
    try {
        found = lookup ? lookup(name, revision) : std::nullopt;
    } catch (const std::exception& e) {
        return fail(name_pointer, std::string("dataset '") + name + "' cannot be read: " + e.what());
    }
    if (!found) {
        if (revision && lookup && lookup(name, std::nullopt))
            return fail(pointer + "/revision",
                        "dataset '" + name + "' has no revision " + std::to_string(*revision));
        return fail(name_pointer, "no dataset named '" + name + "'");
    }
    out.dataset = {{"inline", found->document},
                   {"resolved_from", {{"name", name}, {"revision", found->revision}}}};
    return out;
}

}  // namespace gmdem::io
