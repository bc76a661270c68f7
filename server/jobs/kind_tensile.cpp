#include "server/jobs/engine_bridge.hpp"
#include "server/jobs/job_kind.hpp"

namespace gmdem::server {

void register_tensile_kind(KindRegistry& registry) {
    JobKind kind{"tensile", "job-tensile", "ASTM D6693 tensile test of a bonded-sphere sheet",
                 run_engine_job};
    kind.runs_in_worker = true;
    registry.add(std::move(kind));
}

}  // namespace gmdem::server
