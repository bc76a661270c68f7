#include "server/jobs/child_progress.hpp"

#include <algorithm>

namespace gmdem::server {

ChildProgress::ChildProgress(std::size_t total, std::function<void(const io::Progress&)> report)
    : total_(total), report_(std::move(report)) {}

void ChildProgress::running(const std::string& label, double fraction) {
    std::lock_guard lock(mutex_);
    running_[label] = std::clamp(fraction, 0.0, 1.0);
    report_locked();
}

void ChildProgress::done(const std::string& label, bool succeeded) {
    std::lock_guard lock(mutex_);
    running_.erase(label);
    ++done_;
    if (!succeeded) ++failed_;
    report_locked();
}

void ChildProgress::report_locked() {
    if (!report_) return;
    double sum = static_cast<double>(done_);
    for (const auto& [label, f] : running_) sum += f;
    io::Progress p;
    p.fraction = total_ ? std::min(1.0, sum / static_cast<double>(total_)) : 1.0;
    p.step = done_;
    p.message = std::to_string(done_) + "/" + std::to_string(total_) + " children done" +
                (failed_ ? " (" + std::to_string(failed_) + " failed)" : std::string()) + ", " +
                std::to_string(running_.size()) + " running";
    report_(p);
}

}  // namespace gmdem::server
