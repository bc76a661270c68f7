#pragma once
// Method + path pattern -> handler. A pattern is "/"-separated segments; "{name}" captures a segment,
// optionally followed by a literal suffix ("{id}:cancel"). Unknown path: 404; known path, other method:
// 405 with Allow.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "server/http/message.hpp"

namespace gmdem::server::http {

using PathParams = std::map<std::string, std::string>;
using Handler = std::function<Response(const Request&, const PathParams&)>;

class Router {
  public:
    void add(const std::string& method, const std::string& pattern, Handler handler);
    Response dispatch(const Request& request) const;

  private:
    struct Route {
        std::string method, pattern;
        std::vector<std::string> segments;
        Handler handler;
    };
    static bool match(const Route& route, const std::vector<std::string>& segments, PathParams& params);
    std::vector<Route> routes_;
};

std::vector<std::string> split_path(const std::string& path);

}  // namespace gmdem::server::http
