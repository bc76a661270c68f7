#pragma once
// Live sessions, so that shutdown can close idle keep-alive connections and let busy ones finish.
#include <atomic>
#include <functional>
#include <list>
#include <memory>
#include <mutex>

namespace gmdem::server::http {

class Drainable {
  public:
    virtual ~Drainable() = default;
    virtual void drain() = 0;  // called from any thread; closes when the current response is written
};

class ConnectionTracker {
  public:
    void add(const std::shared_ptr<Drainable>& session);
    void drain_all();
    std::size_t live();
    bool draining() const { return draining_; }
    // Event streams hold a connection for as long as a job runs: at most `limit` at once, so that streams
    // cannot take every file descriptor. Returns false (and takes nothing) when the limit is reached.
    bool try_open_stream(std::size_t limit);
    void close_stream();
    std::size_t open_streams() const { return streams_; }

  private:
    std::mutex mutex_;
    std::list<std::weak_ptr<Drainable>> sessions_;
    std::atomic<bool> draining_{false};
    std::atomic<std::size_t> streams_{0};
};

}  // namespace gmdem::server::http
