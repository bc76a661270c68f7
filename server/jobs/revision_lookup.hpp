#pragma once
// The store as the lookup a job's reference to a revisioned document resolves against (name, revision or
// the latest): what engine/io/parameter_resolution.hpp and dataset_resolution.hpp read in gmdemd.
#include "engine/io/revisioned_documents.hpp"
#include "server/store/store.hpp"

namespace gmdem::server {

// Yields the resource's content column of the revision. The store must outlive the lookup.
io::RevisionLookup store_revision_lookup(Store& store, const RevisionedResource& resource);

}  // namespace gmdem::server
