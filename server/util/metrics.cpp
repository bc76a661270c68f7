#include "server/util/metrics.hpp"

#include <sstream>

namespace gmdem::server {

Metrics::Metrics() : bounds_s_{0.1, 0.5, 1, 5, 10, 30, 60, 300, 900, 3600, 14400} {}

void Metrics::count_request(const std::string& route, int status_code) {
    std::lock_guard lock(mutex_);
    ++requests_[{route, status_code}];
}

void Metrics::observe_job_duration(const std::string& kind, double seconds) {
    std::lock_guard lock(mutex_);
    auto& h = durations_[kind];
    if (h.buckets.empty()) h.buckets.assign(bounds_s_.size(), 0);
    for (std::size_t i = 0; i < bounds_s_.size(); ++i)
        if (seconds <= bounds_s_[i]) {
            ++h.buckets[i];
            break;
        }
    h.sum += seconds;
    ++h.count;
}

void Metrics::render(std::string& out) const {
    std::lock_guard lock(mutex_);
    std::ostringstream os;
    os << "# HELP gmdem_http_requests_total HTTP requests answered, by route pattern and status code.\n"
       << "# TYPE gmdem_http_requests_total counter\n";
    for (const auto& [key, n] : requests_)
        os << "gmdem_http_requests_total{route=\"" << key.first << "\",code=\"" << key.second << "\"} " << n
           << "\n";
    os << "# HELP gmdem_job_duration_seconds Wall time of finished job runs, by kind.\n"
       << "# TYPE gmdem_job_duration_seconds histogram\n";
    for (const auto& [kind, h] : durations_) {
        std::uint64_t cumulative = 0;
        for (std::size_t i = 0; i < bounds_s_.size(); ++i) {
            cumulative += h.buckets[i];
            os << "gmdem_job_duration_seconds_bucket{kind=\"" << kind << "\",le=\"" << bounds_s_[i] << "\"} "
               << cumulative << "\n";
        }
        os << "gmdem_job_duration_seconds_bucket{kind=\"" << kind << "\",le=\"+Inf\"} " << h.count << "\n"
           << "gmdem_job_duration_seconds_sum{kind=\"" << kind << "\"} " << h.sum << "\n"
           << "gmdem_job_duration_seconds_count{kind=\"" << kind << "\"} " << h.count << "\n";
    }
    out += os.str();
}

}  // namespace gmdem::server
