#pragma once
// RFC 9457 problem details (application/problem+json): type, title, status, detail, and for
// validation failures "errors": [{"pointer": "/specimen/scale", "message": "..."}].
#include <string>
#include <vector>

#include "engine/io/schema_validator.hpp"
#include "server/http/message.hpp"

namespace gmdem::server::http {

// {pointer (RFC 6901 into the request body, "" = the whole body), message}: the validator's own type.
using FieldError = gmdem::io::ValidationError;

// slug: the last part of the type URI, "urn:gmdem:problem:<slug>".
Response problem(int status, const std::string& slug, const std::string& title, const std::string& detail);
// The same with "errors": [{pointer, message}] naming the one place in the body the problem is about.
Response problem_at(int status, const std::string& slug, const std::string& title, const std::string& detail,
                    const std::string& pointer, const std::string& message);
Response validation_problem(const std::string& detail, const std::vector<FieldError>& errors);
Response not_found(const std::string& detail);

}  // namespace gmdem::server::http
