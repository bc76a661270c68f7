#include <charconv>

#include "engine/io/dataset_checks.hpp"
#include "server/api/body_parse.hpp"
#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"
#include "server/http/problem.hpp"

namespace gmdem::server::api {

using nlohmann::json;

namespace {
std::string dataset_location(const DatasetRecord& d) {
    return "/v1/datasets/" + d.name + "?revision=" + std::to_string(d.revision);
}
}  // namespace

// POST /v1/datasets {name, material, notes?, tests}: a new revision of that name (201); the same document
// as the latest revision answers 200 with that revision and writes nothing.
Response datasets_create(ApiContext& c, const Request& req, const PathParams&) {
    Response error;
    auto body = parse_json_body(req, error);
    if (!body) return error;
    const auto errors = gmdem::io::check_dataset(*body, c.validator.registry());
    if (!errors.empty()) return http::validation_problem("the dataset is not valid; see errors", errors);
    const auto put = c.store.put_dataset(body->at("name").get<std::string>(), *body);
    Response r = json_response(put.created ? 201 : 200, dataset_view(put.dataset));
    r.headers.emplace_back("Location", dataset_location(put.dataset));
    return r;
}

// GET /v1/datasets: the latest revision of every dataset (name, revision, test_count, created_at).
Response datasets_list(ApiContext& c, const Request&, const PathParams&) {
    json list = json::array();
    for (const auto& d : c.store.list_datasets()) list.push_back(dataset_list_view(d));
    return json_response(200, {{"datasets", list}});
}

// GET /v1/datasets/{name}[?revision=K]
Response datasets_get(ApiContext& c, const Request& req, const PathParams& p) {
    const std::string& name = p.at("name");
    int revision = 0;
    const auto q = req.query();
    if (auto it = q.find("revision"); it != q.end()) {
        const std::string& s = it->second;
        auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), revision);
        if (ec != std::errc() || end != s.data() + s.size() || revision < 1)
            return http::problem(400, "bad-query", "Bad query parameter", "revision must be an integer >= 1");
    }
    auto d = c.store.get_dataset(name, revision);
    if (!d)
        return http::not_found(revision && c.store.get_dataset(name, 0)
                                   ? "dataset '" + name + "' has no revision " + std::to_string(revision)
                                   : "no dataset named '" + name + "'");
    return json_response(200, dataset_view(*d));
}

}  // namespace gmdem::server::api
