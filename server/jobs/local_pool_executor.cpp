#include "server/jobs/local_pool_executor.hpp"

#include <iostream>

namespace gmdem::server {

LocalPoolExecutor::LocalPoolExecutor(JobLifecycle& lifecycle, int workers,
                                     std::chrono::milliseconds poll_interval)
    : lifecycle_(lifecycle), workers_(workers), poll_interval_(poll_interval) {}

LocalPoolExecutor::~LocalPoolExecutor() {
    shutdown(std::chrono::steady_clock::now() + std::chrono::seconds(30));
    std::lock_guard lock(mutex_);
    for (auto& t : threads_)
        if (t.joinable()) t.detach();  // only reached if a job ignored its cancel flag for 30 s
}

void LocalPoolExecutor::spawn_locked() {
    ++active_workers_;
    threads_.emplace_back([this] { worker_loop(); });
}

void LocalPoolExecutor::start() {
    std::lock_guard lock(mutex_);
    for (int i = 0; i < workers_; ++i) spawn_locked();
}

void LocalPoolExecutor::wake() {
    std::lock_guard lock(mutex_);
    ++wake_generation_;
    cv_.notify_all();
}

void LocalPoolExecutor::cancel(const std::string& job_id) {
    std::lock_guard lock(mutex_);
    if (auto it = running_.find(job_id); it != running_.end()) *it->second.cancel = true;
}

bool LocalPoolExecutor::lend_slot(const std::string& job_id) {
    std::lock_guard lock(mutex_);
    auto it = running_.find(job_id);
    if (it == running_.end() || it->second.lent) return false;
    it->second.lent = true;
    --slots_in_use_;
    // Enough idle threads for the free slots: a thread is idle when it neither runs nor claims a job (one
    // that has taken a slot and is still claiming is not, or a free slot could be left without a thread).
    const int idle = active_workers_ - busy_threads_;
    if (!stopping_ && idle < workers_ - slots_in_use_) spawn_locked();
    cv_.notify_all();
    return true;
}

void LocalPoolExecutor::adopt(std::vector<JobRecord> jobs) {
    std::lock_guard lock(mutex_);
    for (auto& j : jobs) to_adopt_.push_back(std::move(j));
}

void LocalPoolExecutor::worker_loop() {
    std::unique_lock lock(mutex_);
    while (!stopping_) {
        if (slots_in_use_ >= workers_) {  // every slot taken: wait for one
            cv_.wait(lock);
            continue;
        }
        ++slots_in_use_;
        ++busy_threads_;
        const auto generation = wake_generation_;
        lock.unlock();
        std::optional<JobRecord> job;
        bool adopted = false;
        {
            std::lock_guard adopt_lock(mutex_);
            if (!to_adopt_.empty()) {
                job = std::move(to_adopt_.back());
                to_adopt_.pop_back();
                adopted = true;
            }
        }
        if (!job) {
            try {
                job = lifecycle_.claim();
            } catch (const std::exception& e) {
                std::cerr << "gmdemd: claiming a job failed: " << e.what() << "\n";
            }
        }
        lock.lock();
        if (!job) {
            --slots_in_use_;
            --busy_threads_;
            cv_.wait_for(lock, poll_interval_, [&] { return stopping_ || wake_generation_ != generation; });
            continue;
        }
        auto flag = std::make_shared<std::atomic<bool>>(job->cancel_requested || stopping_);
        running_[job->id] = Running{flag, false};
        lock.unlock();
        try {
            if (adopted)
                lifecycle_.reattach_job(*job, *flag, stopping_);
            else
                lifecycle_.run_claimed_job(*job, *flag, stopping_);
        } catch (const std::exception& e) {  // a store error while finishing: the job stays for recovery
            std::cerr << "gmdemd: recording job " << job->id << " failed: " << e.what() << "\n";
        }
        lock.lock();
        if (auto it = running_.find(job->id); it != running_.end()) {
            if (!it->second.lent) --slots_in_use_;
            running_.erase(it);
        }
        --busy_threads_;
        cv_.notify_all();  // a slot is free
    }
    --active_workers_;
    done_cv_.notify_all();
}

bool LocalPoolExecutor::shutdown(std::chrono::steady_clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    stopping_ = true;
    for (auto& [id, r] : running_) *r.cancel = true;
    cv_.notify_all();
    const bool all_stopped = done_cv_.wait_until(lock, deadline, [&] { return active_workers_ == 0; });
    if (!all_stopped) return false;
    std::vector<std::thread> threads = std::move(threads_);
    threads_.clear();
    lock.unlock();
    for (auto& t : threads)
        if (t.joinable()) t.join();
    return true;
}

std::size_t LocalPoolExecutor::running_jobs() const {
    std::lock_guard lock(mutex_);
    return running_.size();
}

std::vector<std::string> LocalPoolExecutor::running_ids() const {
    std::lock_guard lock(mutex_);
    std::vector<std::string> ids;
    for (const auto& [id, r] : running_) ids.push_back(id);
    return ids;
}

std::size_t LocalPoolExecutor::threads() const {
    std::lock_guard lock(mutex_);
    return threads_.size();
}

}  // namespace gmdem::server
