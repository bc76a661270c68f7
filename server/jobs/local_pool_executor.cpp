#include "server/jobs/local_pool_executor.hpp"

#include <iostream>

namespace gmdem::server {

LocalPoolExecutor::LocalPoolExecutor(JobLifecycle& lifecycle, int workers, std::chrono::milliseconds poll_interval)
    : lifecycle_(lifecycle), workers_(workers), poll_interval_(poll_interval) {}

LocalPoolExecutor::~LocalPoolExecutor() {
    shutdown(std::chrono::steady_clock::now() + std::chrono::seconds(30));
    for (auto& t : threads_)
        if (t.joinable()) t.detach();  // only reached if a job ignored its cancel flag for 30 s
}

void LocalPoolExecutor::start() {
    std::lock_guard lock(mutex_);
    active_workers_ = workers_;
    for (int i = 0; i < workers_; ++i) threads_.emplace_back([this] { worker_loop(); });
}

void LocalPoolExecutor::wake() {
    std::lock_guard lock(mutex_);
    ++wake_generation_;
    wake_cv_.notify_all();
}

void LocalPoolExecutor::cancel(const std::string& job_id) {
    std::lock_guard lock(mutex_);
    if (auto it = running_.find(job_id); it != running_.end()) *it->second = true;
}

void LocalPoolExecutor::worker_loop() {
    while (!stopping_) {
        std::optional<JobRecord> job;
        try {
            job = lifecycle_.claim();
        } catch (const std::exception& e) {
            std::cerr << "gmdemd: claiming a job failed: " << e.what() << "\n";
        }
        if (!job) {
            std::unique_lock lock(mutex_);
            const auto generation = wake_generation_;
            wake_cv_.wait_for(lock, poll_interval_, [&] { return stopping_ || wake_generation_ != generation; });
            continue;
        }
        auto flag = std::make_shared<std::atomic<bool>>(job->cancel_requested || stopping_);
        {
            std::lock_guard lock(mutex_);
            running_[job->id] = flag;
            if (stopping_) *flag = true;
        }
        try {
            lifecycle_.run_claimed_job(*job, *flag, stopping_);
        } catch (const std::exception& e) {  // a store error while finishing: the job stays for recovery
            std::cerr << "gmdemd: recording job " << job->id << " failed: " << e.what() << "\n";
        }
        std::lock_guard lock(mutex_);
        running_.erase(job->id);
    }
    std::lock_guard lock(mutex_);
    --active_workers_;
    done_cv_.notify_all();
}

bool LocalPoolExecutor::shutdown(std::chrono::steady_clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    stopping_ = true;
    for (auto& [id, flag] : running_) *flag = true;
    wake_cv_.notify_all();
    const bool all_stopped = done_cv_.wait_until(lock, deadline, [&] { return active_workers_ == 0; });
    lock.unlock();
    if (all_stopped)
        for (auto& t : threads_)
            if (t.joinable()) t.join();
    return all_stopped;
}

std::size_t LocalPoolExecutor::running_jobs() const {
    std::lock_guard lock(mutex_);
    return running_.size();
}

std::vector<std::string> LocalPoolExecutor::running_ids() const {
    std::lock_guard lock(mutex_);
    std::vector<std::string> ids;
    for (const auto& [id, flag] : running_) ids.push_back(id);
    return ids;
}

}  // namespace gmdem::server
