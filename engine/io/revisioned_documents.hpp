#pragma once
// Revisioned documents: named JSON documents (parameter sets, datasets) whose revisions 1, 2, ... never
// change once written. A job names one by NAME (the latest revision) or by NAME and revision; a lookup
// finds it: the offline CLI reads schemas/FOLDER/NAME.json (revision 1), gmdemd its store
// (server/jobs/revision_lookup.hpp). Each kind is one DocumentKind (parameter_set_documents() in
// engine/io/parameter_resolution.hpp, dataset_documents() in engine/io/dataset_resolution.hpp).
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/schema_validator.hpp"

namespace gmdem::io {

// What the engine needs to know about one kind of revisioned document.
struct DocumentKind {
    std::string noun;    // "parameter set": names the kind in messages
    std::string schema;  // "parameter-set": the schema a document must pass ("" = none)
    // The checks beyond the schema (dataset_checks.hpp); null: the schema alone. Errors point into the
    // document.
    std::function<std::vector<ValidationError>(const nlohmann::json&, const SchemaRegistry&)> check;
    // The member of a document that a job reads ("parameters"); "" = the whole document.
    std::string content;
};

// A document's errors: kind.check, else the schema (which the registry must have); then a "name" that
// matches kDocumentNamePattern.
std::vector<ValidationError> check_document(const DocumentKind& kind, const nlohmann::json& document,
                                            const SchemaRegistry& registry);
// False for a schema folder from before the kind existed: its documents are then not checked (files) or
// not seeded.
bool registry_knows(const DocumentKind& kind, const SchemaRegistry& registry);

// Names of every kind: 1 to 64 characters of a-z, 0-9, '.', '_' and '-', starting with a letter or digit.
inline constexpr const char* kDocumentNamePattern = "^[a-z0-9][a-z0-9._-]{0,63}$";
bool is_document_name(const std::string& name);

struct DocumentRevision {
    nlohmann::json document;  // what a job reads: the kind's content member, or the whole document
    int revision = 1;
};

// name, revision (nullopt = latest) -> the revision, or nullopt when the name or that revision is absent.
// May throw std::runtime_error for a store that cannot be read (a broken file names itself).
using RevisionLookup =
    std::function<std::optional<DocumentRevision>(const std::string& name, std::optional<int> revision)>;

// Documents stored as DIR/NAME.json, each holding revision 1. With a registry each file read is checked
// (check_document; a bad file throws std::runtime_error naming it and its first error); its "name" must
// equal NAME.
RevisionLookup directory_documents(const std::filesystem::path& dir, const DocumentKind& kind,
                                   const SchemaRegistry* registry = nullptr);

// Where a job names a revision: the name, the revision if given, and the pointers errors name.
struct RevisionReference {
    std::string name;
    std::optional<int> revision;
    std::string name_pointer;      // "/dataset", "/dataset/name"
    std::string revision_pointer;  // "/dataset/revision"
};

// The revision a reference names; nullopt with one error appended (a bad name, an unknown name or
// revision, a store that cannot be read) otherwise.
std::optional<DocumentRevision> find_revision(const DocumentKind& kind, const RevisionLookup& lookup,
                                              const RevisionReference& reference,
                                              std::vector<ValidationError>& errors);

// A reference's "revision" value: an integer from 1 to 10^9, else nullopt.
std::optional<int> revision_number(const nlohmann::json& value);

}  // namespace gmdem::io
