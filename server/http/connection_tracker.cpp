#include "server/http/connection_tracker.hpp"

namespace gmdem::server::http {

void ConnectionTracker::add(const std::shared_ptr<Drainable>& session) {
    std::lock_guard lock(mutex_);
    sessions_.remove_if([](const auto& w) { return w.expired(); });
    sessions_.push_back(session);
}

void ConnectionTracker::drain_all() {
    draining_ = true;
    std::lock_guard lock(mutex_);
    for (auto& w : sessions_)
        if (auto s = w.lock()) s->drain();
}

std::size_t ConnectionTracker::live() {
    std::lock_guard lock(mutex_);
    sessions_.remove_if([](const auto& w) { return w.expired(); });
    return sessions_.size();
}

bool ConnectionTracker::try_open_stream(std::size_t limit) {
    std::size_t n = streams_.load();
    while (n < limit)
        if (streams_.compare_exchange_weak(n, n + 1)) return true;
    return false;
}

void ConnectionTracker::close_stream() {
    --streams_;
}

}  // namespace gmdem::server::http
