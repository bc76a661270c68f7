#include "server/api/body_parse.hpp"
#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/problem.hpp"
#include "server/jobs/dataset_resolver.hpp"
#include "server/jobs/parameter_resolver.hpp"
#include "server/jobs/submission_checks.hpp"
#include "server/util/ids.hpp"

namespace gmdem::server::api {

using nlohmann::json;

namespace {
bool valid_idempotency_key(const std::string& key) {
    if (key.empty() || key.size() > 255) return false;
    for (unsigned char c : key)
        if (c < 0x21 || c > 0x7e) return false;
    return true;
}
}  // namespace

// POST /v1/jobs: validate, resolve parameters, commit, then answer 201 (200 for an idempotent replay).
Response jobs_create(ApiContext& c, const Request& req, const PathParams&) {
    Response error;
    auto body = parse_json_body(req, error);
    if (!body) return error;
    auto errors = c.validator.check_job(*body);
    if (!errors.empty()) return http::validation_problem("the job is not valid; see errors", errors);
    const std::string kind_name = body->value("kind", "");
    const JobKind* kind = c.kinds.find(kind_name);
    if (!kind)
        return http::validation_problem("unknown job kind",
                                        {{"/kind", "this server has no kind '" + kind_name + "'"}});
    errors = complete_and_check_at_submission(*body, c.validator);
    if (!errors.empty())
        return http::validation_problem("the job would fail when it runs; see errors", errors);
    // Sweep and calibration jobs have no parameters of their own: their children are resolved one by one.
    ResolvedParameters resolved;
    if (body->contains("parameters")) {
        resolved = resolve_parameters((*body)["parameters"], c.store, &c.validator.registry());
        if (!resolved.errors.empty())
            return http::validation_problem("the job's parameters cannot be resolved", resolved.errors);
    }
    // Any kind whose body names a measured dataset gets it resolved now, to the exact revision it will read.
    nlohmann::json resolved_dataset;
    if (body->contains("dataset")) {
        auto d = resolve_dataset((*body)["dataset"], c.store, &c.validator.registry());
        if (!d.errors.empty())
            return http::validation_problem("the job's dataset cannot be resolved", d.errors);
        resolved_dataset = std::move(d.dataset);
    }

    NewJob nj;
    nj.kind = kind->name;
    nj.label = body->value("label", "");
    nj.priority = body->value("priority", 0);
    nj.job = *body;
    nj.resolved_parameters = resolved.parameters;
    nj.parameter_set = resolved.set;
    nj.parameter_set_revision = resolved.revision;
    nj.resolved_dataset = std::move(resolved_dataset);
    nj.request_hash = fnv1a64_hex(body->dump());
    const std::string key = req.header("idempotency-key");
    if (!key.empty() || req.headers.count("idempotency-key")) {
        if (!valid_idempotency_key(key))
            return http::problem(400, "bad-idempotency-key", "Bad Idempotency-Key",
                                 "Idempotency-Key must be 1 to 255 visible ASCII characters");
        nj.idempotency_key = key;
    }
    auto result = c.store.insert_job(nj);
    if (result.outcome == InsertOutcome::KeyConflict)
        return http::problem(422, "idempotency-key-reused", "Idempotency-Key reused",
                             "Idempotency-Key '" + key + "' was used for job " + result.job.id +
                                 " with a different body; use a new key for a different job");
    Response r =
        json_response(result.outcome == InsertOutcome::Created ? 201 : 200, job_view(result.job, true));
    r.headers.emplace_back("Location", "/v1/jobs/" + result.job.id);
    if (result.outcome == InsertOutcome::Created && c.executor) c.executor->wake();
    return r;
}

}  // namespace gmdem::server::api
