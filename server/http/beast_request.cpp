#include "server/http/beast_request.hpp"

#include <cctype>

namespace gmdem::server::http {

Request from_beast(const BeastRequest& req, std::string remote) {
    Request r;
    r.method = std::string(req.method_string());
    r.target = std::string(req.target());
    for (const auto& field : req) {
        std::string name(field.name_string());
        for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        r.headers[name] = std::string(field.value());
    }
    r.body = req.body();
    r.remote = std::move(remote);
    return r;
}

}  // namespace gmdem::server::http
