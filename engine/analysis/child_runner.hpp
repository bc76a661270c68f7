#pragma once
// How sweeps and calibrations run their child jobs. A ChildRunner runs one child tensile or puncture job
// and returns its summary (io::RunOutcome::summary); the job is fully resolved (its "parameters" member is
// {"inline": {...complete set...}}). It throws io::JobError when the child fails (io::JobCancelled when it
// was cancelled). The offline CLI passes in_process_child_runner (io::run_job in this process); the server
// passes one that submits an ordinary child job and waits for it, so every child is a job of its own.
#include <atomic>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/io/job_runner.hpp"

namespace gmdem::analysis {

// job: the resolved child job; label: a short human-readable name for it ("E_i search 2: E_i=2.1e9").
using ChildRunner = std::function<nlohmann::json(const nlohmann::json& job, const std::string& label)>;

struct InProcessRunnerOptions {
    int threads = 0;  // engine threads per child (0: the job's numerics.threads / all)
    const std::atomic<bool>* cancel = nullptr;  // polled by every child (io::RunContext::cancel)
    // Called before each child starts (label) and with each child's progress; either may be empty.
    std::function<void(const std::string& label)> on_child_start;
    std::function<void(const std::string& label, const io::Progress&)> on_child_progress;
};

// Runs each child with io::run_job in this thread, writing no artifacts; returns the summary. Any
// std::exception other than io::JobError / io::JobCancelled is rethrown as io::JobError.
ChildRunner in_process_child_runner(InProcessRunnerOptions options = {});

}  // namespace gmdem::analysis
