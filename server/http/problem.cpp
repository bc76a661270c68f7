#include "server/http/problem.hpp"

#include <nlohmann/json.hpp>

namespace gmdem::server::http {

namespace {
nlohmann::json base(int status, const std::string& slug, const std::string& title,
                    const std::string& detail) {
    return {{"type", "urn:gmdem:problem:" + slug}, {"title", title}, {"status", status}, {"detail", detail}};
}
Response make(int status, const nlohmann::json& body) {
    Response r;
    r.status = status;
    r.content_type = "application/problem+json";
    r.body = body.dump();
    return r;
}
}  // namespace

Response problem(int status, const std::string& slug, const std::string& title, const std::string& detail) {
    return make(status, base(status, slug, title, detail));
}

Response validation_problem(const std::string& detail, const std::vector<FieldError>& errors) {
    auto body = base(422, "validation", "The request body is not a valid document", detail);
    body["errors"] = nlohmann::json::array();
    for (const auto& e : errors) body["errors"].push_back({{"pointer", e.pointer}, {"message", e.message}});
    return make(422, body);
}

Response not_found(const std::string& detail) {
    return problem(404, "not-found", "Not found", detail);
}

}  // namespace gmdem::server::http
