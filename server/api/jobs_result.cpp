#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

// GET /v1/jobs/{id}/result: the summary of a succeeded job; 409 while it is not (the body says why).
Response jobs_result(ApiContext& c, const Request&, const PathParams& p) {
    Response error;
    auto job = find_job(c.store, p.at("id"), error);
    if (!job) return error;
    if (job->status != kSucceeded || job->summary.is_null()) {
        std::string detail =
            "job " + job->id + " is " + job->status + "; a result exists once it has succeeded";
        if (!job->problem.is_null()) detail += " (it failed: " + job->problem.value("detail", "") + ")";
        return http::problem(409, "no-result", "No result yet", detail);
    }
    return json_response(200, job->summary);
}

}  // namespace gmdem::server::api
