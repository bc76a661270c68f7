#include "engine/analysis/child_runner.hpp"

namespace gmdem::analysis {

ChildRunner in_process_child_runner(InProcessRunnerOptions options) {
    return [options](const nlohmann::json& job, const std::string& label) -> nlohmann::json {
        if (options.on_child_start) options.on_child_start(label);
        io::RunContext ctx;
        ctx.threads = options.threads;
        ctx.cancel = options.cancel;
        if (options.on_child_progress)
            ctx.on_progress = [&options, &label](const io::Progress& p) {
                options.on_child_progress(label, p);
            };
        try {
            return io::run_job(job, ctx).summary;
        } catch (const io::JobError&) {
            throw;
        } catch (const io::JobCancelled&) {
            throw;
        } catch (const std::exception& e) {
            throw io::JobError(std::string("internal error: ") + e.what());
        }
    };
}

}  // namespace gmdem::analysis
