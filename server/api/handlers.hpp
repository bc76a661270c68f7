#pragma once
// One function per endpoint (per resource for revisioned documents); routes.cpp registers them all in one
// place.
#include "server/api/api_context.hpp"
#include "server/http/router.hpp"

namespace gmdem::server::api {

using http::PathParams;
using http::Request;
using http::Response;

Response jobs_create(ApiContext& c, const Request& req, const PathParams& p);
Response jobs_get(ApiContext& c, const Request& req, const PathParams& p);
Response jobs_list(ApiContext& c, const Request& req, const PathParams& p);
Response jobs_cancel(ApiContext& c, const Request& req, const PathParams& p);
Response jobs_result(ApiContext& c, const Request& req, const PathParams& p);
Response jobs_curve(ApiContext& c, const Request& req, const PathParams& p);
Response jobs_artifacts_list(ApiContext& c, const Request& req, const PathParams& p);
Response jobs_artifact_get(ApiContext& c, const Request& req, const PathParams& p);
Response jobs_events(ApiContext& c, const Request& req, const PathParams& p);
// The routes of each revisioned resource (server/api/revisioned_documents.cpp).
Response documents_create(const RevisionedResource& resource, ApiContext& c, const Request& req,
                          const PathParams& p);
Response documents_list(const RevisionedResource& resource, ApiContext& c, const Request& req,
                        const PathParams& p);
Response documents_get(const RevisionedResource& resource, ApiContext& c, const Request& req,
                       const PathParams& p);
Response health(ApiContext& c, const Request& req, const PathParams& p);
Response openapi(ApiContext& c, const Request& req, const PathParams& p);
Response schema_file(ApiContext& c, const Request& req, const PathParams& p);
Response metrics(ApiContext& c, const Request& req, const PathParams& p);

void register_routes(http::Router& router, ApiContext& c);

}  // namespace gmdem::server::api
