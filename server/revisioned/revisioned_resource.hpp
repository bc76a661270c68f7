#pragma once
// A revisioned resource: one kind of revisioned document (engine/io/revisioned_documents.hpp) as gmdemd
// serves, stores and seeds it. What differs between parameter sets and datasets is a field here; the store
// (server/store/documents_store.cpp), the routes (server/api/revisioned_documents.cpp), the seeding
// (server/jobs/seed_documents.cpp) and the lookup jobs resolve against (server/jobs/revision_lookup.cpp)
// are written once against it. Each kind is declared in one file: parameter_sets.cpp, datasets.cpp.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/revisioned_documents.hpp"
#include "server/store/records.hpp"

namespace gmdem::server {

// One column of a resource's table besides name, revision and created_at.
struct StoredColumn {
    enum class Type { kText, kInteger, kJson };
    std::string name;
    Type type = Type::kText;
    bool listed = true;  // false: left out of list results (a large document)
};

struct RevisionedResource {
    const io::DocumentKind& document;  // noun, schema and checks of a body
    std::string path;                  // "parameter-sets": /v1/PATH[/{name}], and schemas/PATH/ is seeded
    std::string list_member;           // "parameter_sets": GET /v1/PATH answers {LIST_MEMBER: [...]}
    std::string table;                 // "parameter_sets" in gmdem.sqlite (server/store/migrations.cpp)
    std::vector<StoredColumn> columns;
    // A valid body's value for each column, as {COLUMN: value}.
    std::function<nlohmann::json(const nlohmann::json& body)> columns_of;
    std::string content_column;  // the JSON column a job's reference reads (io::DocumentRevision)
    // true: a body equal to the latest revision's (as parsed JSON) adds none; POST answers 200 with it.
    bool same_body_adds_no_revision = false;
    // The API's view of a record: full for GET /v1/PATH/{name}, else a list entry (unlisted columns null).
    std::function<nlohmann::json(const DocumentRecord& record, bool full)> view;
};

const RevisionedResource& parameter_sets_resource();
const RevisionedResource& datasets_resource();
// Every revisioned resource gmdemd seeds, in the order it seeds them.
const std::vector<const RevisionedResource*>& revisioned_resources();

}  // namespace gmdem::server
