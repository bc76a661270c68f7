#include "server/api/handlers.hpp"

namespace gmdem::server::api {

void register_routes(http::Router& router, ApiContext& c) {
    auto bind = [&c](Response (*fn)(ApiContext&, const Request&, const PathParams&)) {
        return [&c, fn](const Request& req, const PathParams& p) { return fn(c, req, p); };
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
    router.add("POST", "/v1/parameter-sets", bind(parameter_sets_create));
    router.add("GET", "/v1/parameter-sets", bind(parameter_sets_list));
    router.add("GET", "/v1/parameter-sets/{name}", bind(parameter_sets_get));
    router.add("POST", "/v1/datasets", bind(datasets_create));
    router.add("GET", "/v1/datasets", bind(datasets_list));
    router.add("GET", "/v1/datasets/{name}", bind(datasets_get));
    router.add("GET", "/v1/health", bind(health));
    router.add("GET", "/v1/openapi.json", bind(openapi));
    router.add("GET", "/v1/{schema}.schema.json", bind(schema_file));
    router.add("GET", "/metrics", bind(metrics));
}

}  // namespace gmdem::server::api
