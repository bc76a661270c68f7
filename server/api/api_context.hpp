#pragma once
// What every endpoint handler may use. Built once by main (or a test) and shared by all handlers.
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "server/http/cross_site.hpp"
#include "server/jobs/executor.hpp"
#include "server/jobs/job_kind.hpp"
#include "server/jobs/job_validation.hpp"
#include "server/store/store.hpp"
#include "server/util/metrics.hpp"

namespace gmdem::server {

struct ApiContext {
    ApiContext(Store& s, const KindRegistry& k, const JobValidator& v, Metrics& m)
        : store(s), kinds(k), validator(v), metrics(m) {}
    Store& store;
    const KindRegistry& kinds;
    const JobValidator& validator;
    Metrics& metrics;
    Executor* executor = nullptr;          // null: jobs are stored but nothing runs them (tests)
    std::filesystem::path artifacts_root;  // DATA_DIR/artifacts
    std::string openapi_json;              // schemas/openapi.json, read at start
    std::string token;                     // "" = no authentication
    http::CrossSitePolicy cross_site;  // which browser origins may call (main fills in the listen address)
    std::size_t max_body_bytes = 1 << 20;
    int workers = 0;
    std::chrono::milliseconds events_heartbeat{15000};
    std::function<void(const std::string&)> log;  // one line per request; null = silent
};

}  // namespace gmdem::server
