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

}  // namespace gmdem::server::http
