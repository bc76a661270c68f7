#pragma once
// JSON Schema validation of jobs, parameter sets and parameters against schemas/*.schema.json (draft 7,
// valijson), shared by the `gmdem` CLI and the `gmdemd` server. Errors come back one per offending
// field, each with an RFC 6901 pointer into the document and a one-sentence reason.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gmdem::io {

struct ValidationError {
    std::string pointer;  // RFC 6901 JSON pointer into the document ("" = the document itself)
    std::string message;  // one sentence: the reason, e.g. "must be > 0", "unknown key"
};

// "POINTER: message" ("message" alone for the document itself): the line the CLI and logs print.
std::string format_error(const ValidationError& error);

class SchemaRegistry {
  public:
    // Loads every *.schema.json in dir; a file NAME.schema.json is the schema "NAME". $ref to a sibling
    // file ("parameters.schema.json#/properties/x") is resolved by reading it from dir.
    // Throws std::runtime_error naming the file when a schema cannot be read, parsed or compiled.
    static SchemaRegistry load(const std::filesystem::path& dir);

    // Validates doc against the schema schema_name ("job", "parameter-set", "parameters", ...).
    // When doc is an object whose "kind" is a string K and a schema "SCHEMA_NAME-K" exists, doc is
    // validated against that one directly, so errors are those of the kind's schema only.
    // Empty result: valid. Throws std::invalid_argument for an unknown schema_name. Thread-safe.
    std::vector<ValidationError> validate(const std::string& schema_name, const nlohmann::json& doc) const;

    bool has(const std::string& schema_name) const;
    const std::filesystem::path& dir() const;
    std::vector<std::string> names() const;  // sorted

    struct Impl;

  private:
    std::shared_ptr<const Impl> impl_;
};

// $GMDEM_SCHEMA_DIR if set and non-empty, else the compiled-in GMDEM_SCHEMA_DIR_DEFAULT when that
// directory exists, else /usr/share/gmdem/schemas.
std::filesystem::path default_schema_dir();

// RFC 6901 helpers.
std::string json_pointer_escape(const std::string& token);  // "~" -> "~0", "/" -> "~1"

}  // namespace gmdem::io
