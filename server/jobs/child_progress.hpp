#pragma once
// A parent job's progress from its children's: fraction = (children done + the fractions of the children
// running) / children in all; message "D/N children done (F failed), R running". Thread-safe: the children of
// a parallel sweep report from several threads, and report() is called under one lock.
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include "engine/io/job_runner.hpp"

namespace gmdem::server {

class ChildProgress {
  public:
    ChildProgress(std::size_t total, std::function<void(const io::Progress&)> report);
    void running(const std::string& label, double fraction);  // a child's own progress while it runs
    void done(const std::string& label, bool succeeded);      // a child ended (or could not start)

  private:
    void report_locked();
    std::mutex mutex_;
    std::size_t total_, done_ = 0, failed_ = 0;
    std::map<std::string, double> running_;
    std::function<void(const io::Progress&)> report_;
};

}  // namespace gmdem::server
