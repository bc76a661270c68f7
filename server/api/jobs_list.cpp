#include <charconv>

#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

using nlohmann::json;

namespace {
// The page token is opaque to clients: "p" + the hex created_seq of the last job returned.
std::string encode_token(std::int64_t seq) {
    char buf[24];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, seq, 16);
    (void)ec;
    return "p" + std::string(buf, end);
}
bool decode_token(const std::string& t, std::int64_t& seq) {
    if (t.size() < 2 || t.size() > 17 || t[0] != 'p') return false;
    auto [end, ec] = std::from_chars(t.data() + 1, t.data() + t.size(), seq, 16);
    return ec == std::errc() && end == t.data() + t.size() && seq > 0;
}
Response bad_query(const std::string& detail) {
    return http::problem(400, "bad-query", "Bad query parameter", detail);
}
}  // namespace

// GET /v1/jobs?status=&kind=&label=&parent_id=&page_size=&page_token=: newest first.
Response jobs_list(ApiContext& c, const Request& req, const PathParams&) {
    const auto q = req.query();
    JobFilter f;
    auto get = [&](const char* k) {
        auto it = q.find(k);
        return it == q.end() ? std::string() : it->second;
    };
    f.status = get("status");
    f.kind = get("kind");
    f.label = get("label");
    f.parent_id = get("parent_id");
    if (!f.status.empty() && f.status != kQueued && f.status != kRunning && f.status != kSucceeded &&
        f.status != kFailed && f.status != kCancelled)
        return bad_query("status must be one of queued, running, succeeded, failed, cancelled");
    int page_size = 50;
    if (const auto s = get("page_size"); !s.empty()) {
        auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), page_size);
        if (ec != std::errc() || end != s.data() + s.size() || page_size < 1 || page_size > 1000)
            return bad_query("page_size must be an integer from 1 to 1000");
    }
    if (const auto t = get("page_token"); !t.empty() && !decode_token(t, f.before_seq))
        return bad_query("page_token is not a token this server returned");
    f.limit = page_size + 1;
    auto jobs = c.store.list_jobs(f);
    json out = {{"jobs", json::array()}};
    const bool more = static_cast<int>(jobs.size()) > page_size;
    if (more) jobs.resize(static_cast<std::size_t>(page_size));
    for (const auto& j : jobs) out["jobs"].push_back(job_view(j, false));
    out["next_page_token"] = more ? json(encode_token(jobs.back().created_seq)) : json(nullptr);
    return json_response(200, out);
}

}  // namespace gmdem::server::api
