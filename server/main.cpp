// gmdemd: the gmdem job server.
//   gmdemd --listen 127.0.0.1:8080 --data-dir ./var [--workers N] [--threads-per-job T] [--token-file F]
//          [--schema-dir D] [--max-particles N] [--io-threads K] [--allow-origin ORIGIN ...]
//          [--max-connections C] [--max-event-streams S] [--executor local|slurm|in-process] ...
// Defaults: loopback only; T = 1 engine thread per job; N = max(1, cores / T) workers; every simulation a
// `gmdem worker` process of its own (server/README.md lists every option).
// DATA_DIR/gmdem.sqlite is the store; SHARED_DIR (default DATA_DIR) holds runs/JOB_ID/ (the worker's job
// file, progress, log) and artifacts/JOB_ID/ (its result).
// SIGTERM/SIGINT: stop accepting, finish in-flight answers, stop running jobs at a safe point and leave
// them queued (no attempt used; Slurm jobs go on and are re-attached), exit 0 within 10 s.
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/version.hpp"
#include "server/api/request_handler.hpp"
#include "server/http/auth.hpp"
#include "server/http/http_server.hpp"
#include "server/jobs/child_jobs.hpp"
#include "server/jobs/local_pool_executor.hpp"
#include "server/jobs/local_worker_launcher.hpp"
#include "server/jobs/seed_documents.hpp"
#include "server/jobs/slurm_launcher.hpp"
#include "server/store/startup_recovery.hpp"
#include "server/store/storage_full.hpp"

namespace fs = std::filesystem;
using namespace gmdem::server;

namespace {

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

// Every command-line option, with its default.
struct DaemonOptions {
    std::string listen = "127.0.0.1:8080";
    std::string data_dir = "./var";
    int threads_per_job = 1;
    int workers = -1;
    int io_threads = 2;
    std::string token_file;
    std::string schema_dir;
    std::size_t max_particles = 500'000;  // about 3 x the paper's largest specimen (171,384 spheres)
    std::string executor_name = "local";
    std::string worker_binary;
    std::string shared_dir;
    double job_timeout_s = 0;
    std::size_t job_memory_mb = 0;
    double cancel_grace_s = 5;
    SlurmOptions slurm;
    std::vector<std::string> allowed_origins;
    std::size_t max_connections = 0, max_event_streams = 0;
};

void add_options(CLI::App& app, DaemonOptions& o) {
    app.add_option("--listen", o.listen, "HOST:PORT to listen on (loopback by default)")
        ->capture_default_str();
    app.add_option("--data-dir", o.data_dir, "folder for gmdem.sqlite and artifacts/")->capture_default_str();
    app.add_option("--workers", o.workers,
                   "jobs run at once (default: cores / threads-per-job; 0: queue only)");
    app.add_option("--threads-per-job", o.threads_per_job, "engine threads each job runs with")
        ->capture_default_str()
        ->check(CLI::Range(1, 1024));
    app.add_option("--io-threads", o.io_threads, "HTTP I/O threads")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
    app.add_option("--token-file", o.token_file,
                   "file whose first line is the bearer token every route but /v1/health needs");
    app.add_option("--schema-dir", o.schema_dir,
                   "folder of the JSON Schemas, openapi.json and parameter-sets/");
    app.add_option("--max-particles", o.max_particles, "largest specimen (spheres) a job may ask for")
        ->capture_default_str();
    app.add_option("--executor", o.executor_name,
                   "where simulations run: local (a worker process each, on this machine), slurm (an sbatch "
                   "each), in-process (threads of the daemon; no isolation, for comparison)")
        ->capture_default_str()
        ->check(CLI::IsMember({"local", "slurm", "in-process"}));
    app.add_option(
        "--worker-binary", o.worker_binary,
        "the gmdem executable workers run (default: beside gmdemd, else on PATH); under Slurm, its "
        "path on the compute nodes");
    app.add_option("--shared-dir", o.shared_dir,
                   "folder for runs/ and artifacts/ (default: DATA_DIR); under Slurm, on a filesystem the "
                   "compute nodes share");
    app.add_option("--job-timeout", o.job_timeout_s,
                   "wall-time limit of one simulation job in seconds (0: none)")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    app.add_option("--job-memory-mb", o.job_memory_mb,
                   "memory (address-space) limit of one simulation job in MiB (0: none)")
        ->capture_default_str();
    app.add_option("--cancel-grace", o.cancel_grace_s,
                   "seconds between SIGTERM and SIGKILL when a job is stopped")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    app.add_option("--slurm-partition", o.slurm.partition, "sbatch --partition");
    app.add_option("--slurm-account", o.slurm.account, "sbatch --account");
    app.add_option("--slurm-sbatch-arg", o.slurm.extra_args,
                   "one more sbatch argument (repeat the option for more)");
    app.add_option("--slurm-poll-ms", o.slurm.poll_interval_ms,
                   "how often squeue is asked about gmdem's jobs")
        ->capture_default_str()
        ->check(CLI::Range(50, 60000));
    app.add_option(
        "--allow-origin", o.allowed_origins,
        "a web origin (http://host:port) whose pages may call this daemon; repeatable; '*' for any "
        "(other cross-site browser requests get 403)");
    app.add_option("--max-connections", o.max_connections,
                   "connections served at once (default: from the file descriptor limit; more get 503)");
    app.add_option("--max-event-streams", o.max_event_streams,
                   "event streams open at once (default: from the file descriptor limit; more get 503)");
}

// What runs the simulations: a worker process each (local), an sbatch each (slurm), or none (in-process).
std::unique_ptr<WorkerLauncher> make_launcher(DaemonOptions& o) {
    if (o.executor_name == "in-process") return nullptr;
    const WorkerLimits limits{o.threads_per_job, o.job_memory_mb, o.job_timeout_s};
    const auto grace = std::chrono::milliseconds(static_cast<long>(o.cancel_grace_s * 1000));
    // Absolute: workers start in their run folder (under Slurm, on another node).
    fs::path binary = o.worker_binary.empty() ? default_worker_binary() : fs::path(o.worker_binary);
    if (!binary.empty()) binary = fs::absolute(binary);
    if (binary.empty())
        throw std::runtime_error("no gmdem worker binary beside gmdemd or on PATH; give --worker-binary");
    if (o.executor_name == "local")
        return std::make_unique<LocalWorkerLauncher>(LocalWorkerOptions{binary, limits, grace});
    o.slurm.binary = binary;
    o.slurm.limits = limits;
    o.slurm.cancel_grace = grace;
    return std::make_unique<SlurmLauncher>(o.slurm);
}

// Jobs left running at start-up: a committed result is taken as it is; runs that outlive the daemon (Slurm)
// and are alive or have a recorded handle are re-attached (returned, and kept out of `keep_running`'s
// requeue); StartupRecovery puts the rest back in the queue.
std::vector<JobRecord> take_over_running_jobs(Store& store, JobLifecycle& lifecycle, WorkerLauncher* launcher,
                                              std::set<std::string>& keep_running) {
    std::vector<JobRecord> reattach;
    // Runs alive now, by gmdem id: a crash between sbatch and recording its id left no handle.
    std::set<std::string> alive;
    const std::string launcher_name = launcher ? launcher->name() : "";
    if (launcher && launcher->runs_outlive_daemon()) {
        try {
            alive = launcher->live_job_ids();
        } catch (const std::exception& e) {
            std::cerr << "gmdemd: cannot list the " << launcher->name() << " runs alive (" << e.what()
                      << "); only those with a recorded handle are re-attached\n";
        }
    }
    for (const JobRecord& job : store.running_jobs()) {
        try {
            if (lifecycle.finish_from_committed_result(job)) {
                std::cerr << "gmdemd: job " << job.id << " had committed its result before the restart\n";
                continue;
            }
        } catch (const std::exception& e) {
            // A full disk: the job is requeued and its worker, seeing the committed result, ends at once.
            if (!is_storage_full(e)) throw;
        }
        const bool recorded = job.runner == launcher_name && !job.runner_handle.empty();
        if (launcher && launcher->runs_outlive_daemon() && (recorded || alive.count(job.id))) {
            keep_running.insert(job.id);
            reattach.push_back(job);
        }
    }
    return reattach;
}

// The shipped parameter sets and datasets; a full disk postpones them to the next start.
void seed_shipped_documents(Store& store, const JobValidator& validator, const fs::path& schemas) {
    try {
        for (const RevisionedResource* r : revisioned_resources())
            if (int n = seed_documents(store, validator, *r, schemas / r->path); n > 0)
                std::cerr << "gmdemd: seeded " << n << " " << r->document.noun << "(s) from "
                          << (schemas / r->path) << "\n";
    } catch (const std::exception& e) {
        if (!is_storage_full(e)) throw;
        std::cerr << "gmdemd: the disk is full: shipped parameter sets and datasets not seeded yet\n";
    }
}

// Waits for SIGINT or SIGTERM, then drains: in-flight answers finish, running jobs stop at a safe point and
// stay queued; a job that ignores its cancel flag is requeued here and the process leaves without it.
int drain_on_signal(const sigset_t& signals, http::HttpServer& server, LocalPoolExecutor& executor,
                    Store& store) {
    int sig = 0;
    sigwait(&signals, &sig);
    std::cerr << "gmdemd: signal " << sig << ": draining" << std::endl;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(8);
    server.stop(std::chrono::milliseconds(2000));
    if (!executor.shutdown(deadline)) {
        for (const auto& id : executor.running_ids()) store.requeue_interrupted(id);
        std::cerr << "gmdemd: a running job did not stop in time; requeued, exiting" << std::endl;
        std::_Exit(0);
    }
    std::cerr << "gmdemd: stopped" << std::endl;
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"gmdemd: the gmdem job server (JSON over HTTP, SQLite queue, HDF5 results)"};
    DaemonOptions o;
    add_options(app, o);
    CLI11_PARSE(app, argc, argv);

    // Signals are taken by sigwait() in drain_on_signal; every thread started from here on inherits the mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    signal(SIGPIPE, SIG_IGN);

    try {
        // Under Slurm the slots bound the jobs in flight on the cluster, not this machine's cores.
        if (o.workers < 0)
            o.workers =
                o.executor_name == "slurm"
                    ? 256
                    : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / o.threads_per_job);
        const int workers = o.workers;
        const fs::path data(o.data_dir);
        const fs::path shared = o.shared_dir.empty() ? data : fs::path(o.shared_dir);
        fs::create_directories(data);
        fs::create_directories(shared / "artifacts");
        fs::create_directories(shared / "runs");
        const fs::path schemas =
            o.schema_dir.empty() ? gmdem::io::default_schema_dir() : fs::path(o.schema_dir);
        const std::unique_ptr<WorkerLauncher> launcher = make_launcher(o);

        Store store(data / "gmdem.sqlite");
        const auto log_line = [](const std::string& line) { std::cerr << line + "\n"; };
        KindRegistry kinds;
        register_builtin_kinds(kinds);
        Metrics metrics;
        LifecycleOptions lifecycle_options;
        lifecycle_options.artifacts_root = shared / "artifacts";
        lifecycle_options.threads_per_job = o.threads_per_job;
        lifecycle_options.runs_root = shared / "runs";
        lifecycle_options.launcher = launcher.get();
        JobLifecycle lifecycle(store, kinds, &metrics, lifecycle_options);
        std::set<std::string> keep_running;
        std::vector<JobRecord> reattach =
            take_over_running_jobs(store, lifecycle, launcher.get(), keep_running);
        StartupRecovery recovery(store, log_line, keep_running);  // a full disk postpones it
        if (!reattach.empty())
            std::cerr << "gmdemd: re-attaching to " << reattach.size() << " " << launcher->name()
                      << " job(s)\n";
        JobValidator validator(schemas, o.max_particles);
        seed_shipped_documents(store, validator, schemas);
        // Sweep and calibration children are ordinary jobs; a sweep runs up to `workers` of them at once.
        ChildJobs children(store, validator, workers);
        lifecycle.set_child_jobs(&children);
        LocalPoolExecutor executor(lifecycle, workers);
        executor.adopt(std::move(reattach));
        children.set_executor(&executor);

        ApiContext context{store, kinds, validator, metrics};
        context.executor = &executor;
        context.artifacts_root = shared / "artifacts";
        if (fs::exists(schemas / "openapi.json")) context.openapi_json = read_file(schemas / "openapi.json");
        if (!o.token_file.empty()) context.token = http::read_token_file(o.token_file);
        context.workers = workers;
        context.log = log_line;
        api::RequestHandler handler(context);

        http::ServerOptions so;
        http::parse_listen_address(o.listen, so.host, so.port);
        so.io_threads = o.io_threads;
        so.max_connections = o.max_connections;
        so.max_event_streams = o.max_event_streams;
        http::HttpServer server(handler, so);
        context.cross_site = {so.host, server.port(), o.allowed_origins, !context.token.empty()};
        server.start();
        executor.start();
        std::cerr << "gmdemd " << gmdem::engine_version() << ": listening on http://" << so.host << ":"
                  << server.port() << " (data " << data.string() << ", " << workers << " worker(s) x "
                  << o.threads_per_job << " thread(s), executor " << o.executor_name << ", schemas "
                  << schemas.string() << (context.token.empty() ? "" : ", token required") << ", at most "
                  << server.budget().max_connections << " connections and "
                  << server.budget().max_event_streams << " event streams for " << server.budget().fd_limit
                  << " file descriptors)" << std::endl;
        return drain_on_signal(signals, server, executor, store);
    } catch (const std::exception& e) {
        std::cerr << "gmdemd: " << e.what() << std::endl;
        return 1;
    }
}
