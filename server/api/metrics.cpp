#include <sstream>

#include "server/api/handlers.hpp"

namespace gmdem::server::api {

// GET /metrics: Prometheus text exposition format 0.0.4.
Response metrics(ApiContext& c, const Request&, const PathParams&) {
    std::ostringstream os;
    os << "# HELP gmdem_jobs Jobs in the store, by status and kind.\n# TYPE gmdem_jobs gauge\n";
    for (const auto& s : c.store.count_jobs())
        os << "gmdem_jobs{status=\"" << s.status << "\",kind=\"" << s.kind << "\"} " << s.count << "\n";
    os << "# HELP gmdem_queue_depth Jobs waiting for a worker.\n# TYPE gmdem_queue_depth gauge\n"
       << "gmdem_queue_depth " << c.store.queue_depth() << "\n";
    os << "# HELP gmdem_running_jobs Jobs this daemon runs now.\n# TYPE gmdem_running_jobs gauge\n"
       << "gmdem_running_jobs " << (c.executor ? c.executor->running_jobs() : 0) << "\n";
    std::string out = os.str();
    c.metrics.render(out);
    Response r;
    r.content_type = "text/plain; version=0.0.4; charset=utf-8";
    r.body = std::move(out);
    return r;
}

}  // namespace gmdem::server::api
