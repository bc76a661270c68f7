#include "server/jobs/engine_bridge.hpp"

namespace gmdem::server {

RunOutcome run_engine_job(const nlohmann::json& job, const RunContext& ctx) {
    return gmdem::io::run_job(job, ctx);
}

}  // namespace gmdem::server
