#include "server/jobs/worker_run.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/io/worker_files.hpp"

namespace gmdem::server {

namespace fs = std::filesystem;
namespace wf = io::worker_files;

fs::path WorkerPaths::job_file() const {
    return run_dir / wf::kJob;
}
fs::path WorkerPaths::log_file() const {
    return run_dir / "worker.log";
}

void prepare_worker_run(const WorkerPaths& paths, const nlohmann::json& engine_job) {
    std::error_code ec;
    fs::create_directories(paths.run_dir, ec);
    if (ec) throw std::runtime_error("cannot create " + paths.run_dir.string() + ": " + ec.message());
    fs::remove(paths.run_dir / wf::kProblem, ec);
    fs::remove(paths.run_dir / wf::kProgress, ec);
    // A worker killed before it committed leaves its staging folder (ID.tmp-XXXXXX) beside the result.
    const std::string stem = paths.artifact_dir.filename().string() + ".tmp-";
    for (const auto& e : fs::directory_iterator(paths.artifact_dir.parent_path(), ec))
        if (e.path().filename().string().rfind(stem, 0) == 0) fs::remove_all(e.path(), ec);
    wf::write_atomically(paths.job_file(), engine_job.dump() + "\n");
}

WorkerLeftovers collect_worker_run(const WorkerPaths& paths) {
    WorkerLeftovers out;
    if (wf::result_committed(paths.artifact_dir)) {
        auto summary = wf::read_json(paths.artifact_dir / wf::kSummary);
        auto curve = wf::read_json(paths.artifact_dir / wf::kCurve);
        if (summary && summary->is_object()) {
            out.committed = true;
            out.summary = std::move(*summary);
            out.curve = curve ? std::move(*curve) : nlohmann::json();
            return out;
        }
    }
    if (auto p = wf::read_json(paths.run_dir / wf::kProblem); p && p->is_object())
        out.problem = std::move(*p);
    return out;
}

std::optional<io::Progress> read_worker_progress(const WorkerPaths& paths, fs::file_time_type& after_mtime) {
    std::error_code ec;
    const fs::path file = paths.run_dir / wf::kProgress;
    const auto mtime = fs::last_write_time(file, ec);
    if (ec || mtime <= after_mtime) return std::nullopt;
    auto j = wf::read_json(file);
    if (!j || !j->is_object()) return std::nullopt;
    after_mtime = mtime;
    io::Progress p;
    p.fraction = j->value("fraction", 0.0);
    p.step = j->value("step", std::uint64_t{0});
    p.message = j->value("message", std::string());
    return p;
}

std::string last_log_line(const WorkerPaths& paths) {
    std::ifstream in(paths.log_file(), std::ios::binary);
    if (!in) return "";
    // Only the tail matters: a long log is read from its last 4 KiB.
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::streamoff>(in.tellg());
    in.seekg(size > 4096 ? size - 4096 : 0);
    std::string line, last;
    while (std::getline(in, line))
        if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
    return last;
}

std::vector<std::string> worker_command(const fs::path& binary, const WorkerPaths& paths,
                                        const WorkerLimits& limits) {
    std::vector<std::string> argv = {binary.string(),
                                     "worker",
                                     paths.job_file().string(),
                                     paths.artifact_dir.string(),
                                     "--threads",
                                     std::to_string(limits.threads)};
    if (limits.memory_mb > 0) argv.insert(argv.end(), {"--memory-mb", std::to_string(limits.memory_mb)});
    if (limits.time_limit_s > 0) {
        std::ostringstream s;
        s << limits.time_limit_s;
        argv.insert(argv.end(), {"--time-limit-s", s.str()});
    }
    return argv;
}

fs::path default_worker_binary() {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        for (const fs::path& candidate :
             {self.parent_path() / "gmdem", self.parent_path().parent_path() / "engine" / "gmdem"})
            if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
    if (const char* path = std::getenv("PATH")) {
        std::stringstream dirs(path);
        std::string dir;
        while (std::getline(dirs, dir, ':'))
            if (!dir.empty() && ::access((fs::path(dir) / "gmdem").c_str(), X_OK) == 0)
                return fs::path(dir) / "gmdem";
    }
    return {};
}

}  // namespace gmdem::server
