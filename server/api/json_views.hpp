#pragma once
// How store records look in API answers, and small helpers every handler uses.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "server/http/message.hpp"
#include "server/store/records.hpp"
#include "server/store/store.hpp"

namespace gmdem::server::api {

// full: also the submitted job and the resolved parameters (GET /v1/jobs/{id}); lists omit them.
nlohmann::json job_view(const JobRecord& job, bool full);
nlohmann::json parameter_set_view(const ParameterSetRecord& set);
// {name, revision, test_count, created_at, href, dataset: the document as posted}; `dataset` can be posted
// again or put inline in a job as it is.
nlohmann::json dataset_view(const DatasetRecord& dataset);
// The list entry: the same without the document.
nlohmann::json dataset_list_view(const DatasetRecord& dataset);
http::Response json_response(int status, const nlohmann::json& body);
// The job named by the path, or the 404 to answer.
std::optional<JobRecord> find_job(Store& store, const std::string& id, http::Response& not_found_out);

}  // namespace gmdem::server::api
