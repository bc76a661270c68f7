#include "server/store/event_notifier.hpp"

#include <vector>

namespace gmdem::server {

EventNotifier::EventNotifier(LatestSeq latest_seq, std::chrono::milliseconds fallback_interval)
    : latest_seq_(std::move(latest_seq)), fallback_interval_(fallback_interval) {}

EventNotifier::~EventNotifier() {
    {
        std::lock_guard lock(poll_mutex_);
        stopping_ = true;
    }
    poll_cv_.notify_all();
    if (poll_thread_.joinable()) poll_thread_.join();
}

std::shared_ptr<void> EventNotifier::subscribe(const std::string& job_id, std::function<void()> on_event) {
    auto cb = std::make_shared<std::function<void()>>(std::move(on_event));
    {
        std::lock_guard lock(mutex_);
        watched_[job_id].callbacks.push_back(cb);
    }
    {
        std::lock_guard lock(poll_mutex_);
        if (!poll_thread_.joinable() && !stopping_) poll_thread_ = std::thread([this] { poll_loop(); });
    }
    // The handle owns nothing but the unsubscribe: a shared_ptr<void> with a custom deleter.
    return std::shared_ptr<void>(nullptr, [this, job_id, cb](void*) { unsubscribe(job_id, cb); });
}

void EventNotifier::unsubscribe(const std::string& job_id, const std::shared_ptr<std::function<void()>>& cb) {
    std::lock_guard lock(mutex_);
    auto it = watched_.find(job_id);
    if (it == watched_.end()) return;
    it->second.callbacks.remove(cb);
    if (it->second.callbacks.empty()) watched_.erase(it);
}

void EventNotifier::fire_locked(Watched& w) {
    // A callback may unsubscribe another one (or itself) of the same job: iterate over a copy.
    std::vector<std::shared_ptr<std::function<void()>>> callbacks(w.callbacks.begin(), w.callbacks.end());
    for (const auto& cb : callbacks) (*cb)();
}

void EventNotifier::notify(const std::string& job_id, std::int64_t seq) {
    std::lock_guard lock(mutex_);
    auto it = watched_.find(job_id);
    if (it == watched_.end()) return;
    it->second.last_seq = std::max(it->second.last_seq, seq);
    fire_locked(it->second);
}

std::size_t EventNotifier::subscriptions() const {
    std::lock_guard lock(mutex_);
    std::size_t n = 0;
    for (const auto& [id, w] : watched_) n += w.callbacks.size();
    return n;
}

void EventNotifier::poll_loop() {
    std::unique_lock plock(poll_mutex_);
    while (!stopping_) {
        poll_cv_.wait_for(plock, fallback_interval_, [this] { return stopping_; });
        if (stopping_) break;
        plock.unlock();
        std::vector<std::string> ids;
        {
            std::lock_guard lock(mutex_);
            for (const auto& [id, w] : watched_) ids.push_back(id);
        }
        for (const auto& id : ids) {
            std::int64_t seq = -1;
            try {
                seq = latest_seq_(id);
            } catch (const std::exception&) {
                continue;  // a busy or failing store: the next round tries again
            }
            std::lock_guard lock(mutex_);
            auto it = watched_.find(id);
            if (it == watched_.end() || seq <= it->second.last_seq) continue;
            it->second.last_seq = seq;
            fire_locked(it->second);
        }
        plock.lock();
    }
}

}  // namespace gmdem::server
