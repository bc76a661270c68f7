#include "server/api/json_views.hpp"

#include "server/http/problem.hpp"
#include "server/util/ids.hpp"

namespace gmdem::server::api {

using nlohmann::json;

namespace {
json time_or_null(const std::string& t) {
    return t.empty() ? json(nullptr) : json(t);
}
}  // namespace

json job_view(const JobRecord& j, bool full) {
    const std::string self = "/v1/jobs/" + j.id;
    json v = {
        {"id", j.id},
        {"kind", j.kind},
        {"label", j.label},
        {"priority", j.priority},
        {"status", j.status},
        {"progress",
         {{"fraction", j.progress_fraction},
          {"step", j.progress_step},
          {"message", j.progress_message},
          {"eta_s", j.status == kRunning && j.progress_eta_s >= 0 ? json(j.progress_eta_s) : json(nullptr)}}},
        {"created_at", j.created_at},
        {"started_at", time_or_null(j.started_at)},
        {"finished_at", time_or_null(j.finished_at)},
        {"attempts", j.attempts},
        {"max_attempts", j.max_attempts},
        {"interruptions", j.interruptions},
        {"cancel_requested", j.cancel_requested},
        {"engine_version", j.engine_version.empty() ? json(nullptr) : json(j.engine_version)},
        {"links",
         {{"self", self},
          {"events", self + "/events"},
          {"result", self + "/result"},
          {"curve", self + "/curve"},
          {"artifacts", self + "/artifacts"},
          {"children", "/v1/jobs?parent_id=" + j.id}}},
    };
    json params = {
        {"set", j.parameter_set.empty() ? json(nullptr) : json(j.parameter_set)},
        {"revision", j.parameter_set_revision > 0 ? json(j.parameter_set_revision) : json(nullptr)}};
    if (full) params["resolved"] = j.resolved_parameters;
    v["parameters"] = params;
    if (!j.resolved_dataset.is_null()) {
        const json& from =
            j.resolved_dataset.contains("resolved_from") ? j.resolved_dataset["resolved_from"] : json();
        v["dataset"] = {{"name", from.is_object() ? from.value("name", json()) : json()},
                        {"revision", from.is_object() ? from.value("revision", json()) : json()}};
    }
    if (!j.parent_id.empty()) v["parent_id"] = j.parent_id;
    if (!j.child_key.empty()) v["child_key"] = j.child_key;
    if (full) v["job"] = j.job;
    if (!j.summary.is_null()) v["summary"] = j.summary;
    if (!j.problem.is_null()) v["problem"] = j.problem;
    return v;
}

http::Response json_response(int status, const json& body) {
    http::Response r;
    r.status = status;
    r.body = body.dump();
    return r;
}

std::optional<JobRecord> find_job(Store& store, const std::string& id, http::Response& not_found_out) {
    std::optional<JobRecord> job;
    if (looks_like_job_id(id)) job = store.get_job(id);
    if (!job) not_found_out = http::not_found("no job with id '" + id + "'");
    return job;
}

}  // namespace gmdem::server::api
