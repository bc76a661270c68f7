#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"

namespace gmdem::server::api {

Response jobs_get(ApiContext& c, const Request&, const PathParams& p) {
    Response error;
    auto job = find_job(c.store, p.at("id"), error);
    if (!job) return error;
    return json_response(200, job_view(*job, true));
}

}  // namespace gmdem::server::api
