#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/content_type.hpp"
#include "server/http/problem.hpp"
#include "server/util/ids.hpp"

namespace gmdem::server::api {

// POST /v1/jobs/{id}:cancel: a queued job is cancelled at once (200); a running one is asked to stop
// and answers 202 (it ends cancelled within about a second); a finished one is a 409. The job's children
// (a sweep's, a calibration's) are cancelled with it, queued ones at once, running ones within a second.
Response jobs_cancel(ApiContext& c, const Request& req, const PathParams& p) {
    if (auto refused = http::check_json_content_type(req))
        return *refused;  // no body needed; a form is not one
    const std::string& id = p.at("id");
    std::vector<std::string> running_children;  // a sweep's children: cancelled with it
    const auto outcome =
        looks_like_job_id(id) ? c.store.request_cancel(id, &running_children) : CancelOutcome::NotFound;
    if (outcome == CancelOutcome::NotFound) return http::not_found("no job with id '" + id + "'");
    auto job = c.store.get_job(id);
    if (outcome == CancelOutcome::AlreadyFinished)
        return http::problem(
            409, "job-finished", "Job already finished",
            "job " + id + " is " + job->status + "; only queued or running jobs can be cancelled");
    if (c.executor) {
        if (outcome == CancelOutcome::RequestedRunning) c.executor->cancel(id);
        for (const auto& child : running_children) c.executor->cancel(child);
    }
    return json_response(outcome == CancelOutcome::CancelledQueued ? 200 : 202, job_view(*job, false));
}

}  // namespace gmdem::server::api
