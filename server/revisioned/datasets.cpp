// Measured datasets as a revisioned resource: POST /v1/datasets {name, material, notes?, tests} adds a
// revision unless the document equals the latest; the table keeps the document and its test count (the
// list shows the count, not the document).
#include "engine/io/dataset_resolution.hpp"
#include "server/revisioned/revisioned_resource.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {

using nlohmann::json;

namespace {
int test_count_of(const json& document) {
    return document.is_object() && document.contains("tests") && document["tests"].is_array()
               ? static_cast<int>(document["tests"].size())
               : 0;
}
}  // namespace

const RevisionedResource& datasets_resource() {
    using Type = StoredColumn::Type;
    static const RevisionedResource resource{
        io::dataset_documents(),
        "datasets",
        "datasets",
        "datasets",
        {{"document_json", Type::kJson, false}, {"test_count", Type::kInteger}},
        [](const json& body) {
            return json{{"document_json", body}, {"test_count", test_count_of(body)}};
        },
        "document_json",
        true,
        [](const DocumentRecord& r, bool full) {
            json v = {{"name", r.name},
                      {"revision", r.revision},
                      {"test_count", r.columns.at("test_count")},
                      {"created_at", r.created_at},
                      {"href", "/v1/datasets/" + r.name + "?revision=" + std::to_string(r.revision)}};
            // The document as posted: it can be posted again or put inline in a job as it is.
            if (full) v["dataset"] = r.columns.at("document_json");
            return v;
        },
    };
    return resource;
}

namespace {
DatasetRecord typed(const DocumentRecord& r) {
    return {r.name, r.revision, r.columns.at("document_json"), r.columns.at("test_count").get<int>(),
            r.created_at};
}
}  // namespace

DatasetPut Store::put_dataset(const std::string& name, const json& document) {
    const auto put = put_document(datasets_resource(), name, document);
    return {typed(put.record), put.created};
}

bool Store::seed_dataset(const std::string& name, const json& document) {
    return seed_document(datasets_resource(), name, document);
}

std::optional<DatasetRecord> Store::get_dataset(const std::string& name, int revision) {
    auto r = get_document(datasets_resource(), name, revision);
    if (!r) return std::nullopt;
    return typed(*r);
}

std::vector<DatasetRecord> Store::list_datasets() {
    std::vector<DatasetRecord> out;
    for (const auto& r : list_documents(datasets_resource())) out.push_back(typed(r));
    return out;
}

}  // namespace gmdem::server
