#pragma once
// The pure request handler: Request -> Response, no sockets. Body limit, bearer token, routing, one
// log line and one metrics count per request; an exception in a handler becomes a 500 problem.
#include <memory>

#include "server/api/api_context.hpp"
#include "server/http/message.hpp"
#include "server/http/router.hpp"

namespace gmdem::server::api {

class RequestHandler {
  public:
    explicit RequestHandler(ApiContext& context);
    http::Response handle(const http::Request& request);
    ApiContext& context() { return context_; }

  private:
    http::Response route(const http::Request& request);
    ApiContext& context_;
    http::Router router_;
};

}  // namespace gmdem::server::api
