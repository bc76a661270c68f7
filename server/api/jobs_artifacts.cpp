#include "server/api/artifact_paths.hpp"
#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

using nlohmann::json;
namespace fs = std::filesystem;

// GET /v1/jobs/{id}/artifacts: the files the job wrote (name, size_bytes, content_type, href).
Response jobs_artifacts_list(ApiContext& c, const Request&, const PathParams& p) {
    Response error;
    auto job = find_job(c.store, p.at("id"), error);
    if (!job) return error;
    json list = json::array();
    std::error_code ec;
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(job_artifact_dir(c.artifacts_root, job->id), ec)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file() && !entry.is_symlink() && valid_artifact_name(name))
            names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    for (const auto& name : names) {
        const auto file = artifact_file(c.artifacts_root, job->id, name);
        if (!file) continue;
        list.push_back({{"name", name},
                        {"size_bytes", fs::file_size(*file, ec)},
                        {"content_type", artifact_content_type(name)},
                        {"href", "/v1/jobs/" + job->id + "/artifacts/" + name}});
    }
    return json_response(200, {{"job_id", job->id}, {"artifacts", list}});
}

// GET /v1/jobs/{id}/artifacts/{name}: the file itself, streamed by the session with Content-Length.
Response jobs_artifact_get(ApiContext& c, const Request&, const PathParams& p) {
    Response error;
    auto job = find_job(c.store, p.at("id"), error);
    if (!job) return error;
    const std::string& name = p.at("name");
    if (!valid_artifact_name(name))
        return http::not_found("artifact names are made of A-Z a-z 0-9 . _ - only; no artifact '" + name +
                               "'");
    auto file = artifact_file(c.artifacts_root, job->id, name);
    if (!file) return http::not_found("job " + job->id + " has no artifact '" + name + "'");
    Response r;
    r.content_type = artifact_content_type(name);
    r.file = *file;
    r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + name + "\"");
    return r;
}

}  // namespace gmdem::server::api
