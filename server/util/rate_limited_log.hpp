#pragma once
// A log line that can repeat very often (accept failing while file descriptors are exhausted) is written at
// most once per interval, with the number of repeats left out since the last one.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>

namespace gmdem::server {

class RateLimitedLog {
  public:
    explicit RateLimitedLog(std::chrono::steady_clock::duration interval) : interval_(interval) {}
    // nullopt: leave this occurrence out. Else: write it, mentioning the returned count of occurrences left
    // out before it.
    std::optional<std::uint64_t> admit(std::chrono::steady_clock::time_point now) {
        std::lock_guard lock(mutex_);
        if (written_ && now - last_ < interval_) {
            ++suppressed_;
            return std::nullopt;
        }
        written_ = true;
        last_ = now;
        const std::uint64_t n = suppressed_;
        suppressed_ = 0;
        return n;
    }

  private:
    std::chrono::steady_clock::duration interval_;
    std::mutex mutex_;
    bool written_ = false;
    std::chrono::steady_clock::time_point last_{};
    std::uint64_t suppressed_ = 0;
};

}  // namespace gmdem::server
