#include "server/api/handlers.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

// GET /v1/openapi.json: schemas/openapi.json as read at start.
Response openapi(ApiContext& c, const Request&, const PathParams&) {
    if (c.openapi_json.empty())
        return http::problem(404, "not-found", "Not found",
                             "this gmdemd found no openapi.json in its schema folder");
    Response r;
    r.body = c.openapi_json;
    return r;
}

}  // namespace gmdem::server::api
