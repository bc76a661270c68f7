#include "engine/io/revisioned_documents.hpp"

#include <fstream>
#include <regex>
#include <stdexcept>

namespace gmdem::io {

using nlohmann::json;

std::vector<ValidationError> check_document(const DocumentKind& kind, const json& document,
                                            const SchemaRegistry& registry) {
    std::vector<ValidationError> errors;
    if (kind.check)
        errors = kind.check(document, registry);
    else if (!kind.schema.empty())
        errors = registry.validate(kind.schema, document);
    if (!errors.empty()) return errors;
    // Every revision is stored and found by its name, whatever the kind's own checks say.
    const json name = document.is_object() ? document.value("name", json()) : json();
    if (!name.is_string())
        errors.push_back({"/name", "must be a string"});
    else if (!is_document_name(name.get<std::string>()))
        errors.push_back({"/name", std::string("must match the pattern ") + kDocumentNamePattern});
    return errors;
}

bool registry_knows(const DocumentKind& kind, const SchemaRegistry& registry) {
    return kind.schema.empty() || registry.has(kind.schema);
}

bool is_document_name(const std::string& name) {
    static const std::regex re(kDocumentNamePattern);
    return std::regex_match(name, re);
}

RevisionLookup directory_documents(const std::filesystem::path& dir, const DocumentKind& kind,
                                   const SchemaRegistry* registry) {
    return [dir, kind, registry](const std::string& name,
                                 std::optional<int> revision) -> std::optional<DocumentRevision> {
        if (!is_document_name(name)) return std::nullopt;  // never build a path from a bad name
        const std::filesystem::path path = dir / (name + ".json");
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
        if (revision && *revision != 1) return std::nullopt;
        const std::string file = kind.noun + " file " + path.string() + ": ";
        std::ifstream in(path, std::ios::binary);
        if (!in) throw std::runtime_error(file + "cannot be opened");
        json doc;
        try {
            doc = json::parse(in);
        } catch (const json::exception& e) {
            throw std::runtime_error(file + "invalid JSON: " + e.what());
        }
        if (registry && registry_knows(kind, *registry)) {
            const auto errors = check_document(kind, doc, *registry);
            if (!errors.empty()) throw std::runtime_error(file + format_error(errors.front()));
        }
        // A file found by its name must carry that name, as the store keys revisions by it.
        const json given = doc.is_object() ? doc.value("name", json()) : json();
        if (given != name)
            throw std::runtime_error(file + "\"name\" is " + given.dump() + ", not the file's name '" + name +
                                     "'");
        if (kind.content.empty()) return DocumentRevision{doc, 1};
        if (!doc.contains(kind.content) || !doc[kind.content].is_object())
            throw std::runtime_error(file + "no \"" + kind.content + "\" object");
        return DocumentRevision{doc[kind.content], 1};
    };
}

std::optional<DocumentRevision> find_revision(const DocumentKind& kind, const RevisionLookup& lookup,
                                              const RevisionReference& reference,
                                              std::vector<ValidationError>& errors) {
    const std::string& name = reference.name;
    auto fail = [&](const std::string& pointer, std::string message) -> std::optional<DocumentRevision> {
        errors.push_back({pointer, std::move(message)});
        return std::nullopt;
    };
    if (!is_document_name(name))
        return fail(reference.name_pointer, std::string("must match the pattern ") + kDocumentNamePattern);
    std::optional<DocumentRevision> found;
    try {
        found = lookup ? lookup(name, reference.revision) : std::nullopt;
    } catch (const std::exception& e) {
        return fail(reference.name_pointer, kind.noun + " '" + name + "' cannot be read: " + e.what());
    }
    if (found) return found;
    if (reference.revision) {
        // The name exists without that revision: say so at the revision, with the latest one.
        std::optional<DocumentRevision> latest;
        try {
            latest = lookup ? lookup(name, std::nullopt) : std::nullopt;
        } catch (const std::exception&) {
        }
        if (latest)
            return fail(reference.revision_pointer,
                        kind.noun + " '" + name + "' has no revision " + std::to_string(*reference.revision) +
                            " (latest: " + std::to_string(latest->revision) + ")");
    }
    return fail(reference.name_pointer, "unknown " + kind.noun + " '" + name + "'");
}

std::optional<int> revision_number(const json& value) {
    if (!value.is_number_integer()) return std::nullopt;
    const auto r = value.get<long long>();
    if (r < 1 || r > 1'000'000'000) return std::nullopt;
    return static_cast<int>(r);
}

}  // namespace gmdem::io
