#include "server/http/content_type.hpp"

#include <cctype>
#include <string>

#include "server/http/problem.hpp"

namespace gmdem::server::http {

namespace {
std::string trimmed_lower(std::string_view s) {
    std::size_t b = 0, e = s.size();
    while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
    std::string out(s.substr(b, e - b));
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}
}  // namespace

bool is_json_media_type(std::string_view content_type) {
    const auto semi = content_type.find(';');
    const std::string type = trimmed_lower(content_type.substr(0, semi));
    const bool json = type == "application/json" || (type.rfind("application/", 0) == 0 && type.size() > 17 &&
                                                     type.compare(type.size() - 5, 5, "+json") == 0);
    if (!json) return false;
    // Parameters: only a UTF-8 charset (or none) is JSON.
    std::string_view rest =
        semi == std::string_view::npos ? std::string_view() : content_type.substr(semi + 1);
    while (!rest.empty()) {
        const auto next = rest.find(';');
        const std::string param = trimmed_lower(rest.substr(0, next));
        if (param.rfind("charset=", 0) == 0) {
            std::string cs = param.substr(8);
            if (cs.size() >= 2 && cs.front() == '"' && cs.back() == '"') cs = cs.substr(1, cs.size() - 2);
            if (cs != "utf-8" && cs != "utf8") return false;
        }
        if (next == std::string_view::npos) break;
        rest = rest.substr(next + 1);
    }
    return true;
}

std::optional<Response> check_json_content_type(const Request& request) {
    const std::string type = request.header("content-type");
    if (request.body.empty() && type.empty()) return std::nullopt;
    if (is_json_media_type(type)) return std::nullopt;
    Response r = problem(415, "unsupported-media-type", "Unsupported media type",
                         type.empty() ? "the request has a body but no Content-Type; send application/json"
                                      : "the body is declared as '" + type.substr(0, 100) +
                                            "'; this server reads application/json (UTF-8) only");
    r.headers.emplace_back("Accept-Post", "application/json");
    return r;
}

}  // namespace gmdem::server::http
