#include <fstream>
#include <sstream>

#include "server/api/handlers.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

// GET /v1/{schema}.schema.json: the JSON Schemas the server validates with, so that the relative $refs of
// /v1/openapi.json ("job.schema.json") resolve against the server itself.
Response schema_file(ApiContext& c, const Request&, const PathParams& p) {
    const std::string& name = p.at("schema");
    bool ok = !name.empty() && name.size() <= 64;
    for (char ch : name) ok = ok && ((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '-');
    if (!ok || !c.validator.registry().has(name)) return http::not_found("no schema named '" + name + "'");
    std::ifstream in(c.validator.schema_dir() / (name + ".schema.json"), std::ios::binary);
    if (!in) return http::not_found("no schema named '" + name + "'");
    std::ostringstream os;
    os << in.rdbuf();
    Response r;
    r.content_type = "application/schema+json";
    r.body = os.str();
    return r;
}

}  // namespace gmdem::server::api
