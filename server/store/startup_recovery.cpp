#include "server/store/startup_recovery.hpp"

#include "server/store/storage_full.hpp"

namespace gmdem::server {

StartupRecovery::StartupRecovery(Store& store, Log log, const std::set<std::string>& keep_running,
                                 std::chrono::milliseconds retry_interval)
    : store_(store), log_(std::move(log)), retry_interval_(retry_interval) {
    for (auto& id : store_.running_job_ids())  // reading works on a full disk
        if (!keep_running.count(id)) ids_.push_back(std::move(id));
    try {
        if (const int n = store_.recover_interrupted_jobs(&ids_); n > 0 && log_)
            log_("gmdemd: " + std::to_string(n) +
                 " job(s) were running when the daemon last stopped; requeued (no attempt used), or failed "
                 "after " +
                 std::to_string(Store::kMaxInterruptions) + " interruptions");
        return;
    } catch (const std::exception& e) {
        if (!is_storage_full(e)) throw;
    }
    pending_ = true;
    if (log_)
        log_("gmdemd: the disk is full: " + std::to_string(ids_.size()) +
             " job(s) left running by the last stop are requeued once there is space; until then writes "
             "answer 507");
    thread_ = std::thread([this] { retry_loop(); });
}

StartupRecovery::~StartupRecovery() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
}

bool StartupRecovery::pending() const {
    std::lock_guard lock(mutex_);
    return pending_;
}

bool StartupRecovery::try_recover() {
    try {
        const int n = store_.recover_interrupted_jobs(&ids_);
        if (log_)
            log_("gmdemd: the disk has room again: " + std::to_string(n) + " interrupted job(s) recovered");
        return true;
    } catch (const std::exception& e) {
        if (is_storage_full(e)) return false;
        if (log_) log_(std::string("gmdemd: recovering interrupted jobs failed: ") + e.what());
        return true;  // not a full disk: retrying would fail the same way
    }
}

void StartupRecovery::retry_loop() {
    std::unique_lock lock(mutex_);
    while (!stopping_) {
        cv_.wait_for(lock, retry_interval_, [this] { return stopping_; });
        if (stopping_) break;
        lock.unlock();
        const bool done = try_recover();
        lock.lock();
        if (done) {
            pending_ = false;
            break;
        }
    }
}

}  // namespace gmdem::server
