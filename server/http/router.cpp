#include "server/http/router.hpp"

#include <set>

#include "server/http/problem.hpp"

namespace gmdem::server::http {

std::vector<std::string> split_path(const std::string& path) {
    std::vector<std::string> out;
    std::size_t start = 0;
    if (!path.empty() && path[0] == '/') start = 1;
    while (start <= path.size()) {
        const auto slash = path.find('/', start);
        out.push_back(path.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
        if (slash == std::string::npos) break;
        start = slash + 1;
    }
    return out;
}

void Router::add(const std::string& method, const std::string& pattern, Handler handler) {
    routes_.push_back({method, pattern, split_path(pattern), std::move(handler)});
}

bool Router::match(const Route& route, const std::vector<std::string>& segments, PathParams& params) {
    if (route.segments.size() != segments.size()) return false;
    PathParams found;
    for (std::size_t i = 0; i < segments.size(); ++i) {
        const std::string& pat = route.segments[i];
        const std::string& seg = segments[i];
        if (pat.size() >= 2 && pat[0] == '{') {
            const auto close = pat.find('}');
            const std::string name = pat.substr(1, close - 1);
            const std::string suffix = pat.substr(close + 1);
            if (seg.size() <= suffix.size() ||
                seg.compare(seg.size() - suffix.size(), suffix.size(), suffix) != 0)
                return false;
            const std::string value = seg.substr(0, seg.size() - suffix.size());
            if (value.find(':') != std::string::npos) return false;  // "{id}" never swallows ":cancel"
            found[name] = value;
        } else if (pat != seg) {
            return false;
        }
    }
    params = std::move(found);
    return true;
}

Response Router::dispatch(const Request& request) const {
    const auto segments = split_path(request.path());
    std::set<std::string> allowed;
    std::string matched_pattern;
    for (const auto& route : routes_) {
        PathParams params;
        if (!match(route, segments, params)) continue;
        const bool head_as_get = request.method == "HEAD" && route.method == "GET";
        if (route.method == request.method || head_as_get) {
            Response r = route.handler(request, params);
            r.route = route.pattern;
            return r;
        }
        allowed.insert(route.method);
        matched_pattern = route.pattern;
    }
    if (allowed.empty()) {
        Response r = not_found("no route for " + request.method + " " + request.path());
        r.route = "unmatched";
        return r;
    }
    std::string allow;
    for (const auto& m : allowed) allow += (allow.empty() ? "" : ", ") + m;
    Response r = problem(405, "method-not-allowed", "Method not allowed",
                         request.method + " is not allowed on " + request.path() + "; allowed: " + allow);
    r.headers.emplace_back("Allow", allow);
    r.route = matched_pattern;
    return r;
}

}  // namespace gmdem::server::http
