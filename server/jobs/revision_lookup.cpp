#include "server/jobs/revision_lookup.hpp"

namespace gmdem::server {

io::RevisionLookup store_revision_lookup(Store& store, const RevisionedResource& resource) {
    return [&store, &resource](const std::string& name,
                               std::optional<int> revision) -> std::optional<io::DocumentRevision> {
        auto r = store.get_document(resource, name, revision.value_or(0));
        if (!r) return std::nullopt;
        return io::DocumentRevision{r->columns.at(resource.content_column), r->revision};
    };
}

}  // namespace gmdem::server
