#pragma once
// Tells event streams that their job has new events, so that no stream polls the store on its own: the
// store calls notify() when it appends an event in this process, and a slow fallback poll (one query per
// watched job, not per stream) catches events another process appended to the same gmdem.sqlite.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace gmdem::server {

class EventNotifier {
  public:
    // latest_seq: the job's newest event seq as stored (the fallback poll's query).
    using LatestSeq = std::function<std::int64_t(const std::string& job_id)>;
    EventNotifier(LatestSeq latest_seq, std::chrono::milliseconds fallback_interval);
    ~EventNotifier();
    EventNotifier(const EventNotifier&) = delete;
    EventNotifier& operator=(const EventNotifier&) = delete;

    // on_event runs (on the store's or the poll's thread) whenever the job may have new events; it must be
    // quick and must not call the store. Destroying the handle unsubscribes; once that returns, on_event is
    // not running and will not run again.
    std::shared_ptr<void> subscribe(const std::string& job_id, std::function<void()> on_event);
    void notify(const std::string& job_id, std::int64_t seq);
    std::size_t subscriptions() const;

  private:
    struct Watched {
        std::list<std::shared_ptr<std::function<void()>>> callbacks;
        std::int64_t last_seq = -1;  // newest seq notified or seen by the poll (-1: not yet read)
    };
    void unsubscribe(const std::string& job_id, const std::shared_ptr<std::function<void()>>& cb);
    void fire_locked(Watched& w);
    void poll_loop();

    LatestSeq latest_seq_;
    std::chrono::milliseconds fallback_interval_;
    mutable std::recursive_mutex mutex_;  // held while callbacks run: unsubscribe waits for them
    std::map<std::string, Watched> watched_;
    std::mutex poll_mutex_;
    std::condition_variable poll_cv_;
    bool stopping_ = false;
    std::thread poll_thread_;  // started by the first subscribe
};

}  // namespace gmdem::server
