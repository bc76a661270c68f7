#pragma once
// How a request's body is delimited must be unambiguous. Beast reads a body as chunked only when the last
// transfer coding is "chunked" and otherwise reads none, so "xchunked" or "chunked, identity" would leave the
// body on the connection to be parsed as a second request (request smuggling behind a proxy that reads the
// codings differently). Only a single "chunked", or none, is accepted; anything else is answered 400 and the
// connection closed.
#include <optional>

#include "server/http/beast_request.hpp"
#include "server/http/message.hpp"

namespace gmdem::server::http {

// The 400 to answer (then close), or nullopt when the framing is one this server reads the same way as any
// other HTTP/1.1 implementation.
std::optional<Response> check_request_framing(const BeastRequest& request);

}  // namespace gmdem::server::http
