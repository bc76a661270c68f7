#pragma once
// Executor on this machine: N worker threads, each running one job at a time with T engine threads.
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "server/jobs/executor.hpp"
#include "server/jobs/job_lifecycle.hpp"

namespace gmdem::server {

class LocalPoolExecutor final : public Executor {
public:
    LocalPoolExecutor(JobLifecycle& lifecycle, int workers, std::chrono::milliseconds poll_interval = std::chrono::milliseconds(500));
    ~LocalPoolExecutor() override;
    void start() override;
    void wake() override;
    void cancel(const std::string& job_id) override;
    bool shutdown(std::chrono::steady_clock::time_point deadline) override;
    std::size_t running_jobs() const override;
    // Ids of the jobs the workers run now (shutdown requeues these if they do not stop in time).
    std::vector<std::string> running_ids() const;

private:
    void worker_loop();
    JobLifecycle& lifecycle_;
    int workers_;
    std::chrono::milliseconds poll_interval_;
    std::vector<std::thread> threads_;
    std::atomic<bool> stopping_{false};
    mutable std::mutex mutex_;
    std::condition_variable wake_cv_, done_cv_;
    std::uint64_t wake_generation_ = 0;
    int active_workers_ = 0;
    std::map<std::string, std::shared_ptr<std::atomic<bool>>> running_;
};

}  // namespace gmdem::server
