#include "engine/version.hpp"
#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"

namespace gmdem::server::api {

// GET /v1/health: liveness (needs no token, so it says nothing about jobs).
Response health(ApiContext&, const Request&, const PathParams&) {
    return json_response(200, {{"status", "ok"}, {"engine_version", gmdem::engine_version()}});
}

}  // namespace gmdem::server::api
