#pragma once
// Cross-site request refusal. With no token (the default), any web page the user opens could otherwise send
// requests to the daemon on loopback: a browser marks such requests with Origin (every cross-origin POST)
// and Sec-Fetch-Site, so a request whose Origin is not the daemon's own address, or that a browser calls
// cross-site, gets 403 unless that origin was allowed (--allow-origin). Clients that are not browsers send
// neither header and are not affected.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "server/http/message.hpp"

namespace gmdem::server::http {

struct CrossSitePolicy {
    std::string listen_host;  // the address the daemon listens on ("127.0.0.1", "::1", "0.0.0.0", ...)
    std::uint16_t port = 0;   // the port it listens on
    // Origins allowed as well ("http://host:port", compared without case; "*" allows every origin).
    std::vector<std::string> allowed_origins;
    // With a token, a page cannot act without it, so an Origin naming the Host the client used is same-origin
    // too (a daemon reached by host name). Without one that would let DNS rebinding through.
    bool token_required = false;
};

// The 403 to answer, or nullopt when the request may proceed.
std::optional<Response> check_cross_site(const Request& request, const CrossSitePolicy& policy);

}  // namespace gmdem::server::http
