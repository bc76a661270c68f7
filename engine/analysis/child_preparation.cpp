#include "engine/analysis/child_preparation.hpp"

#include "engine/io/job_runner.hpp"

namespace gmdem::analysis {

namespace {

std::string join_errors(const std::vector<io::ValidationError>& errors) {
    std::string out;
    for (const auto& e : errors) {
        if (!out.empty()) out += "; ";
        out += io::format_error(e);
    }
    return out;
}

}  // namespace

ChildPreparer make_child_preparer(const io::SchemaRegistry* registry, io::ParameterSetLookup lookup,
                                  io::JobLimits limits) {
    return [registry, lookup = std::move(lookup), limits](const nlohmann::json& job) -> nlohmann::json {
        std::vector<io::ValidationError> errors;
        if (registry && registry->has("job")) errors = registry->validate("job", job);
        if (errors.empty()) errors = io::semantic_check_job(job, limits);
        if (!errors.empty()) throw io::JobError("child job is invalid: " + join_errors(errors));
        io::JobResolution resolved;
        try {
            resolved = io::resolve_job_parameters(job, lookup, registry);
        } catch (const std::exception& e) {
            throw io::JobError(std::string("child job's parameters cannot be resolved: ") + e.what());
        }
        if (!resolved.errors.empty())
            throw io::JobError("child job is invalid: " + join_errors(resolved.errors));
        return resolved.job;
    };
}

}  // namespace gmdem::analysis
