#pragma once
// Beast request -> the pure Request (shared by the session and the fuzz target).
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

#include "server/http/message.hpp"

namespace gmdem::server::http {
using BeastRequest = boost::beast::http::request<boost::beast::http::string_body>;
Request from_beast(const BeastRequest& req, std::string remote);
}  // namespace gmdem::server::http
