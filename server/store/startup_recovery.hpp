#pragma once
// Crash recovery at start-up (Store::recover_interrupted_jobs) that does not stop the daemon when the disk
// is full: the jobs found running stay as they are, the daemon starts (reads work, writes answer 507), and
// the recovery of exactly those jobs is retried every few seconds until it can be written.
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "server/store/store.hpp"

namespace gmdem::server {

class StartupRecovery {
  public:
    using Log = std::function<void(const std::string&)>;
    // Recovers at once every running job but those in keep_running (runs that outlive the daemon, re-attached
    // by the executor); any error but a full disk is thrown as before.
    StartupRecovery(Store& store, Log log, const std::set<std::string>& keep_running = {},
                    std::chrono::milliseconds retry_interval = std::chrono::seconds(5));
    ~StartupRecovery();
    StartupRecovery(const StartupRecovery&) = delete;
    StartupRecovery& operator=(const StartupRecovery&) = delete;
    bool pending() const;

  private:
    bool try_recover();  // true when done (recovered, or nothing to do)
    void retry_loop();
    Store& store_;
    Log log_;
    std::chrono::milliseconds retry_interval_;
    std::vector<std::string> ids_;  // the jobs running at start-up, once recovery had to wait
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    bool pending_ = false, stopping_ = false;
    std::thread thread_;
};

}  // namespace gmdem::server
