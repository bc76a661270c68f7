#include "server/http/auth.hpp"

#include <fstream>
#include <stdexcept>

#include "server/http/problem.hpp"

namespace gmdem::server::http {

bool constant_time_equal(const std::string& a, const std::string& b) {
    // Always walks the expected token's full length, so timing reveals at most the length.
    volatile unsigned char diff = static_cast<unsigned char>(a.size() != b.size());
    for (std::size_t i = 0; i < b.size(); ++i) {
        const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
        diff = static_cast<unsigned char>(diff | (x ^ static_cast<unsigned char>(b[i])));
    }
    return diff == 0;
}

std::optional<Response> check_bearer_token(const Request& request, const std::string& token) {
    if (token.empty() || request.path() == "/v1/health") return std::nullopt;
    const std::string auth = request.header("authorization");
    const std::string prefix = "Bearer ";
    std::string given;
    if (auth.size() > prefix.size() && auth.compare(0, prefix.size(), prefix) == 0)
        given = auth.substr(prefix.size());
    if (!given.empty() && constant_time_equal(given, token)) return std::nullopt;
    Response r = problem(401, "unauthorized", "Unauthorized",
                         auth.empty() ? "this server needs an 'Authorization: Bearer <token>' header"
                                      : "the bearer token is not the one this server was started with");
    r.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"gmdemd\"");
    return r;
}

std::string read_token_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read token file " + path);
    std::string line;
    std::getline(in, line);
    const auto first = line.find_first_not_of(" \t\r\n");
    const auto last = line.find_last_not_of(" \t\r\n");
    if (first == std::string::npos) throw std::runtime_error("token file " + path + " is empty");
    return line.substr(first, last - first + 1);
}

}  // namespace gmdem::server::http
