#include "server/jobs/engine_bridge.hpp"
#include "server/jobs/job_kind.hpp"

namespace gmdem::server {

void register_puncture_kind(KindRegistry& registry) {
    JobKind kind{"puncture", "job-puncture", "ASTM D4833 index puncture of a bonded-sphere disc",
                 run_engine_job};
    kind.runs_in_worker = true;
    registry.add(std::move(kind));
}

}  // namespace gmdem::server
