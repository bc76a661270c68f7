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

  private:
    std::mutex mutex_;
    std::list<std::weak_ptr<Drainable>> sessions_;
    std::atomic<bool> draining_{false};
};

}  // namespace gmdem::server::http
