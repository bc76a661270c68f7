#pragma once
// The threads of the slot kernels' pass (slot_kernel.hpp): the caller and threads - 1 workers
// that live as long as the team. run(fn) calls fn(t) once on every thread t (t = 0 on the caller) and returns
// when all have returned. Between runs the workers spin for kSpinSeconds (a step's serial part is a few
// microseconds), then yield the core until kYieldSeconds, then sleep until the next run; a run wakes a
// sleeping worker with one system call, a spinning one with none. An OpenMP parallel region makes a futex
// system call at every fork and join whether or not a thread sleeps (libgomp's barriers wake
// unconditionally), a cost of the order of a small sheet's whole step on 2 threads.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

namespace gmdem {

class StepTeam {
  public:
    static constexpr double kSpinSeconds = 100e-6;
    static constexpr double kYieldSeconds = 2e-3;

    explicit StepTeam(std::size_t threads = 1) {
        for (std::size_t t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
    }
    StepTeam(const StepTeam&) = delete;
    StepTeam& operator=(const StepTeam&) = delete;
    ~StepTeam() {
        stop_.store(true, std::memory_order_relaxed);
        epoch_.fetch_add(1, std::memory_order_release);
        epoch_.notify_all();
        for (std::thread& w : workers_) w.join();
    }

    std::size_t threads() const { return workers_.size() + 1; }

    // fn(t) on every thread t of the team, t = 0 on the calling thread; returns when every call has returned.
    // fn must not throw.
    template <class F>
    void run(F& fn) {
        if (workers_.empty()) {
            fn(std::size_t{0});
            return;
        }
        job_ = &fn;
        call_ = [](void* f, std::size_t t) { (*static_cast<F*>(f))(t); };
        pending_.store(static_cast<std::uint32_t>(workers_.size()), std::memory_order_relaxed);
        epoch_.fetch_add(1, std::memory_order_release);  // publishes job_, call_ and pending_
        epoch_.notify_all();                             // a system call only if a worker sleeps
        fn(std::size_t{0});
        wait_until([&] { return pending_.load(std::memory_order_acquire) == 0; }, pending_, nullptr);
    }

  private:
    // Spins (pause), then yields, then sleeps on `word` (while it reads `*asleep_value`, when given) until
    // done() is true.
    template <class Done>
    static void wait_until(Done done, std::atomic<std::uint32_t>& word, const std::uint32_t* asleep_value) {
        if (done()) return;
        const auto t0 = std::chrono::steady_clock::now();
        for (unsigned spins = 1;; ++spins) {
            if (done()) return;
            if (spins % 64 != 0) {
#if defined(__x86_64__)
                __builtin_ia32_pause();
#endif
                continue;
            }
            const double waited =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (waited < kSpinSeconds) continue;
            if (waited < kYieldSeconds || asleep_value == nullptr) {
                std::this_thread::yield();
                continue;
            }
            word.wait(*asleep_value, std::memory_order_acquire);
        }
    }

    void work(std::size_t t) {
        std::uint32_t seen = 0;
        for (;;) {
            wait_until([&] { return epoch_.load(std::memory_order_acquire) != seen; }, epoch_, &seen);
            seen = epoch_.load(std::memory_order_acquire);
            if (stop_.load(std::memory_order_relaxed)) return;
            call_(job_, t);
            pending_.fetch_sub(1, std::memory_order_acq_rel);
        }
    }

    std::vector<std::thread> workers_;
    void* job_ = nullptr;
    void (*call_)(void*, std::size_t) = nullptr;
    alignas(64) std::atomic<std::uint32_t> epoch_{0};    // one more per run (and at the end)
    alignas(64) std::atomic<std::uint32_t> pending_{0};  // workers yet to finish this run
    std::atomic<bool> stop_{false};
};

}  // namespace gmdem
