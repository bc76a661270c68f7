#include "engine/io/dataset_resolution.hpp"

#include "engine/io/dataset_checks.hpp"

namespace gmdem::io {

using nlohmann::json;

const DocumentKind& dataset_documents() {
    static const DocumentKind kind{"dataset", "dataset", check_dataset, ""};
    return kind;
}

DatasetLookup directory_datasets(const std::filesystem::path& dir, const SchemaRegistry* registry) {
    return directory_documents(dir, dataset_documents(), registry);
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

    RevisionReference reference{"", std::nullopt, pointer, pointer + "/revision"};
    if (member.is_string()) {
        reference.name = member.get<std::string>();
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
        reference.name = member["name"].get<std::string>();
        reference.name_pointer = pointer + "/name";
        if (member.contains("revision")) {
            reference.revision = revision_number(member["revision"]);
            if (!reference.revision) return fail(reference.revision_pointer, "must be an integer >= 1");
        }
    } else {
        return fail(pointer, "must be a dataset name, {\"name\", \"revision\"?} or a dataset object");
    }

    const auto found = find_revision(dataset_documents(), lookup, reference, out.errors);
    if (!found) return out;
    out.dataset = {{"inline", found->document},
                   {"resolved_from", {{"name", reference.name}, {"revision", found->revision}}}};
    return out;
}

}  // namespace gmdem::io
