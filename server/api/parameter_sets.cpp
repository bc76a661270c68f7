#include <charconv>

#include "server/api/body_parse.hpp"
#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

using nlohmann::json;

// POST /v1/parameter-sets {name, description?, source?, parameters}: a new revision of that name (201).
Response parameter_sets_create(ApiContext& c, const Request& req, const PathParams&) {
    Response error;
    auto body = parse_json_body(req, error);
    if (!body) return error;
    auto errors = c.validator.validate("parameter-set", *body);
    if (!errors.empty())
        return http::validation_problem("the parameter set is not valid; see errors", errors);
    auto set = c.store.put_parameter_set(body->at("name").get<std::string>(), body->value("description", ""),
                                         body->at("parameters"));
    Response r = json_response(201, parameter_set_view(set));
    r.headers.emplace_back("Location",
                           "/v1/parameter-sets/" + set.name + "?revision=" + std::to_string(set.revision));
    return r;
}

// GET /v1/parameter-sets: the latest revision of every set.
Response parameter_sets_list(ApiContext& c, const Request&, const PathParams&) {
    json list = json::array();
    for (const auto& s : c.store.list_parameter_sets()) list.push_back(parameter_set_view(s));
    return json_response(200, {{"parameter_sets", list}});
}

// GET /v1/parameter-sets/{name}[?revision=K]
Response parameter_sets_get(ApiContext& c, const Request& req, const PathParams& p) {
    const std::string& name = p.at("name");
    int revision = 0;
    const auto q = req.query();
    if (auto it = q.find("revision"); it != q.end()) {
        const std::string& s = it->second;
        auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), revision);
        if (ec != std::errc() || end != s.data() + s.size() || revision < 1)
            return http::problem(400, "bad-query", "Bad query parameter", "revision must be an integer >= 1");
    }
    auto set = c.store.get_parameter_set(name, revision);
    if (!set)
        return http::not_found(revision ? "parameter set '" + name + "' has no revision " +
                                              std::to_string(revision)
                                        : "no parameter set named '" + name + "'");
    return json_response(200, parameter_set_view(*set));
}

}  // namespace gmdem::server::api
