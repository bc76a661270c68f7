#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

using nlohmann::json;

namespace {
std::string csv_cell(const json& v) {
    if (v.is_string()) {
        std::string s = v.get<std::string>(), out = "\"";
        for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        return out + "\"";
    }
    return v.is_null() ? std::string() : v.dump();
}

std::string to_csv(const json& curve) {
    std::string out;
    const json& columns = curve.contains("columns") ? curve["columns"] : json::array();
    for (std::size_t i = 0; i < columns.size(); ++i) out += (i ? "," : "") + csv_cell(columns[i]);
    out += "\n";
    if (curve.contains("rows"))
        for (const auto& row : curve["rows"]) {
            for (std::size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + csv_cell(row[i]);
            out += "\n";
        }
    return out;
}
}  // namespace

// GET /v1/jobs/{id}/curve: {"columns": [...], "rows": [[...]]}, or CSV (?format=csv or Accept: text/csv).
Response jobs_curve(ApiContext& c, const Request& req, const PathParams& p) {
    Response error;
    auto job = find_job(c.store, p.at("id"), error);
    if (!job) return error;
    const auto q = req.query();
    std::string format = q.count("format") ? q.at("format") : "";
    if (format.empty()) format = req.header("accept").find("text/csv") != std::string::npos ? "csv" : "json";
    if (format != "csv" && format != "json")
        return http::problem(400, "bad-query", "Bad query parameter", "format must be json or csv");
    auto curve = job->has_curve ? c.store.curve(job->id) : std::nullopt;
    if (!curve)
        return http::problem(
            409, "no-curve", "No curve yet",
            "job " + job->id + " is " + job->status + "; its curve exists once it has succeeded");
    if (format == "json") return json_response(200, *curve);
    Response r;
    r.content_type = "text/csv; charset=utf-8";
    r.body = to_csv(*curve);
    r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + job->id + "-curve.csv\"");
    return r;
}

}  // namespace gmdem::server::api
