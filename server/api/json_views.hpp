#pragma once
// How job records look in API answers (a revisioned document's view is its resource's), and small helpers
// every handler uses.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "server/http/message.hpp"
#include "server/store/records.hpp"
#include "server/store/store.hpp"

namespace gmdem::server::api {

// full: also the submitted job and the resolved parameters (GET /v1/jobs/{id}); lists omit them.
nlohmann::json job_view(const JobRecord& job, bool full);
http::Response json_response(int status, const nlohmann::json& body);
// The job named by the path, or the 404 to answer.
std::optional<JobRecord> find_job(Store& store, const std::string& id, http::Response& not_found_out);

}  // namespace gmdem::server::api
