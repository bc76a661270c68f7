#include "server/http/cross_site.hpp"

#include <cctype>

#include "server/http/problem.hpp"

namespace gmdem::server::http {

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// "http://Host:8080/" -> "http://host:8080" (default ports written out); "" if the origin is not http(s),
// including the opaque origin "null".
std::string normalized_origin(const std::string& origin) {
    const std::string o = lower(origin);
    std::string scheme, rest;
    const char* default_port = "";
    if (o.rfind("http://", 0) == 0) {
        scheme = "http://";
        default_port = "80";
    } else if (o.rfind("https://", 0) == 0) {
        scheme = "https://";
        default_port = "443";
    } else {
        return "";
    }
    rest = o.substr(scheme.size());
    while (!rest.empty() && rest.back() == '/') rest.pop_back();
    if (rest.empty() || rest.find('/') != std::string::npos) return "";
    const auto bracket = rest.rfind(']');
    const auto colon = rest.rfind(':');
    const bool has_port = colon != std::string::npos && (bracket == std::string::npos || colon > bracket);
    return scheme + (has_port ? rest : rest + ":" + default_port);
}

bool is_loopback_or_any(const std::string& host) {
    return host.rfind("127.", 0) == 0 || host == "::1" || host == "0.0.0.0" || host == "::";
}

// The daemon serves plain http: an origin is its own when it is http:// and names its address and port.
bool same_origin(const std::string& origin, const Request& request, const CrossSitePolicy& p) {
    if (origin.rfind("http://", 0) != 0) return false;
    const std::string authority = origin.substr(7);
    const std::string port = std::to_string(p.port);
    const std::string host = lower(p.listen_host);
    const std::string listen = host.find(':') != std::string::npos ? "[" + host + "]" : host;
    if (authority == listen + ":" + port) return true;
    if (is_loopback_or_any(host)) {
        for (const char* alias : {"localhost", "127.0.0.1", "[::1]"})
            if (authority == std::string(alias) + ":" + port) return true;
    }
    if (p.token_required) {
        std::string h = lower(request.header("host"));
        if (!h.empty() && normalized_origin("http://" + h) == origin) return true;
    }
    return false;
}

Response refused(const std::string& detail) {
    return problem(403, "cross-site", "Cross-site request refused",
                   detail +
                       "; a browser page may call this daemon only from its own origin or from one "
                       "started with --allow-origin ORIGIN");
}

}  // namespace

std::optional<Response> check_cross_site(const Request& request, const CrossSitePolicy& policy) {
    const std::string origin = request.header("origin");
    const std::string normalized = normalized_origin(origin);
    for (const auto& allowed : policy.allowed_origins) {
        if (allowed == "*") return std::nullopt;
        if (!normalized.empty() && normalized_origin(allowed) == normalized) return std::nullopt;
    }
    if (!origin.empty()) {
        if (normalized.empty() || !same_origin(normalized, request, policy))
            return refused("the request comes from a web page at origin '" + origin.substr(0, 200) +
                           "', which is not this daemon's");
        return std::nullopt;
    }
    if (lower(request.header("sec-fetch-site")) == "cross-site")
        return refused("the browser marks the request as cross-site (Sec-Fetch-Site)");
    return std::nullopt;
}

}  // namespace gmdem::server::http
