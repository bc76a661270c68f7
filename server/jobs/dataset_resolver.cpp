#include "server/jobs/dataset_resolver.hpp"

#include "server/jobs/revision_lookup.hpp"

namespace gmdem::server {

using nlohmann::json;

gmdem::io::DatasetLookup store_dataset_lookup(Store& store) {
    return store_revision_lookup(store, datasets_resource());
}

gmdem::io::DatasetResolution resolve_dataset(const json& member, Store& store,
                                             const gmdem::io::SchemaRegistry* registry) {
    return gmdem::io::resolve_dataset(member, store_dataset_lookup(store), registry, "/dataset");
}

ResolvedJobDataset resolve_job_dataset(const json& job, Store& store,
                                       const gmdem::io::SchemaRegistry* registry) {
    ResolvedJobDataset out{job, {}};
    if (!job.is_object() || !job.contains("dataset")) return out;
    auto r = resolve_dataset(job["dataset"], store, registry);
    if (!r.errors.empty()) {
        out.errors = std::move(r.errors);
        return out;
    }
    out.job["dataset"] = std::move(r.dataset);
    return out;
}

}  // namespace gmdem::server
