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
    // Replace, not throw on, bytes that are not UTF-8: a detail may quote a client's path or header.
    r.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return r;
}
}  // namespace

Response problem(int status, const std::string& slug, const std::string& title, const std::string& detail) {
    return make(status, base(status, slug, title, detail));
}

Response problem_at(int status, const std::string& slug, const std::string& title, const std::string& detail,
                    const std::string& pointer, const std::string& message) {
    auto body = base(status, slug, title, detail);
    body["errors"] = nlohmann::json::array({{{"pointer", pointer}, {"message", message}}});
    return make(status, body);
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
