#pragma once
// The one call from the server into the engine's simulation entry point (gmdem::io::run_job).
#include "server/jobs/job_kind.hpp"

namespace gmdem::server {
RunOutcome run_engine_job(const nlohmann::json& job, const RunContext& ctx);
}
