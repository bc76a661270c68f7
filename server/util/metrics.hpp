#pragma once
// In-process counters for GET /metrics (Prometheus text format 0.0.4). Job counts by status and queue
// depth come from the store at scrape time; request counts and job durations are counted here.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace gmdem::server {

class Metrics {
  public:
    Metrics();
    void count_request(const std::string& route, int status_code);
    void observe_job_duration(const std::string& kind, double seconds);
    // Appends the counters and the histogram to `out` in exposition format.
    void render(std::string& out) const;

  private:
    mutable std::mutex mutex_;
    std::map<std::pair<std::string, int>, std::uint64_t> requests_;
    std::vector<double> bounds_s_;
    struct Histogram {
        std::vector<std::uint64_t> buckets;  // cumulative at render time, per-bucket here
        double sum = 0;
        std::uint64_t count = 0;
    };
    std::map<std::string, Histogram> durations_;
};

}  // namespace gmdem::server
