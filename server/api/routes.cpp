// Every route in one place, spelled out: tests/integration/openapi_routes_test.cpp reads them from this file.
#include "server/api/handlers.hpp"

namespace gmdem::server::api {

void register_routes(http::Router& router, ApiContext& c) {
    auto bind = [&c](Response (*fn)(ApiContext&, const Request&, const PathParams&)) {
        return [&c, fn](const Request& req, const PathParams& p) { return fn(c, req, p); };
    };
    // The handlers of revisioned_documents.cpp serve every revisioned resource: each route binds its own.
    using DocumentHandler =
        Response (*)(const RevisionedResource&, ApiContext&, const Request&, const PathParams&);
    auto bind_resource = [&c](DocumentHandler fn, const RevisionedResource& r) {
        return [&c, fn, &r](const Request& req, const PathParams& p) { return fn(r, c, req, p); };
    };
    router.add("POST", "/v1/jobs", bind(jobs_create));
    router.add("GET", "/v1/jobs", bind(jobs_list));
    router.add("GET", "/v1/jobs/{id}", bind(jobs_get));
    router.add("POST", "/v1/jobs/{id}:cancel", bind(jobs_cancel));
    router.add("GET", "/v1/jobs/{id}/result", bind(jobs_result));
    router.add("GET", "/v1/jobs/{id}/curve", bind(jobs_curve));
    router.add("GET", "/v1/jobs/{id}/artifacts", bind(jobs_artifacts_list));
    router.add("GET", "/v1/jobs/{id}/artifacts/{name}", bind(jobs_artifact_get));
    router.add("GET", "/v1/jobs/{id}/events", bind(jobs_events));
    router.add("POST", "/v1/parameter-sets", bind_resource(documents_create, parameter_sets_resource()));
    router.add("GET", "/v1/parameter-sets", bind_resource(documents_list, parameter_sets_resource()));
    router.add("GET", "/v1/parameter-sets/{name}", bind_resource(documents_get, parameter_sets_resource()));
    router.add("POST", "/v1/datasets", bind_resource(documents_create, datasets_resource()));
    router.add("GET", "/v1/datasets", bind_resource(documents_list, datasets_resource()));
    router.add("GET", "/v1/datasets/{name}", bind_resource(documents_get, datasets_resource()));
    router.add("GET", "/v1/health", bind(health));
    router.add("GET", "/v1/openapi.json", bind(openapi));
    router.add("GET", "/v1/{schema}.schema.json", bind(schema_file));
    router.add("GET", "/metrics", bind(metrics));
}

}  // namespace gmdem::server::api
