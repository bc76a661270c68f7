// The three routes of every revisioned resource (server/revisioned/revisioned_resource.hpp):
// POST /v1/PATH, GET /v1/PATH, GET /v1/PATH/{name}[?revision=K].
#include <charconv>

#include "server/api/body_parse.hpp"
#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

using nlohmann::json;

// POST /v1/PATH: a new revision of the body's name (201 + Location); 200 with the latest revision and
// nothing written when the resource adds none for an equal body; 422 naming each field at fault.
Response documents_create(const RevisionedResource& resource, ApiContext& c, const Request& req,
                          const PathParams&) {
    Response error;
    auto body = parse_json_body(req, error);
    if (!body) return error;
    const auto errors = io::check_document(resource.document, *body, c.validator.registry());
    if (!errors.empty())
        return http::validation_problem("the " + resource.document.noun + " is not valid; see errors",
                                        errors);
    const auto put = c.store.put_document(resource, body->at("name").get<std::string>(), *body);
    Response r = json_response(put.created ? 201 : 200, resource.view(put.record, true));
    r.headers.emplace_back("Location", "/v1/" + resource.path + "/" + put.record.name +
                                           "?revision=" + std::to_string(put.record.revision));
    return r;
}

// GET /v1/PATH: the latest revision of every name.
Response documents_list(const RevisionedResource& resource, ApiContext& c, const Request&,
                        const PathParams&) {
    json list = json::array();
    for (const auto& d : c.store.list_documents(resource)) list.push_back(resource.view(d, false));
    return json_response(200, {{resource.list_member, list}});
}

// GET /v1/PATH/{name}[?revision=K]
Response documents_get(const RevisionedResource& resource, ApiContext& c, const Request& req,
                       const PathParams& p) {
    const std::string& name = p.at("name");
    int revision = 0;
    const auto q = req.query();
    if (auto it = q.find("revision"); it != q.end()) {
        const std::string& s = it->second;
        auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), revision);
        if (ec != std::errc() || end != s.data() + s.size() || revision < 1)
            return http::problem(400, "bad-query", "Bad query parameter", "revision must be an integer >= 1");
    }
    auto d = c.store.get_document(resource, name, revision);
    const std::string& noun = resource.document.noun;
    // A missing revision of a name that exists says so; else the name is unknown.
    if (!d)
        return http::not_found(revision && c.store.get_document(resource, name, 0)
                                   ? noun + " '" + name + "' has no revision " + std::to_string(revision)
                                   : "no " + noun + " named '" + name + "'");
    return json_response(200, resource.view(*d, true));
}

}  // namespace gmdem::server::api
