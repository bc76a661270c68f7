#include "server/jobs/engine_bridge.hpp"
#include "server/jobs/job_kind.hpp"

namespace gmdem::server {

void register_puncture_kind(KindRegistry& registry) {
    registry.add(
        {"puncture", "job-puncture", "ASTM D4833 index puncture of a bonded-sphere disc", run_engine_job});
}

}  // namespace gmdem::server
