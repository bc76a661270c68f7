#include "server/jobs/submission_checks.hpp"

#include <string>

#include "engine/analysis/discrepancy.hpp"
#include "engine/analysis/sweep.hpp"

namespace gmdem::server {

namespace {

using gmdem::io::ValidationError;
using nlohmann::json;

void check_sweep_grid(const json& job, std::vector<ValidationError>& errors) {
    if (!job.contains("grid") || !job["grid"].is_object()) return;
    double children = 1;  // a double: 30 axes of 10000 values overflow 64 bits, not a double's range
    std::string sizes;
    for (const auto& [path, values] : job["grid"].items()) {
        const std::size_t n = values.is_array() ? values.size() : 1;
        sizes += (sizes.empty() ? "" : " x ") + std::to_string(n);
        children *= static_cast<double>(n);
    }
    if (children <= static_cast<double>(analysis::kMaxSweepChildren)) return;
    const std::string count = children < 1e15 ? std::to_string(static_cast<std::uint64_t>(children))
                                              : std::string("more than 10^15");
    errors.push_back({"/grid", "the grid makes " + count + " children (" + sizes + "), over the limit of " +
                                   std::to_string(analysis::kMaxSweepChildren) + " per sweep"});
}

// The child job a discrepancy block makes (as the analysis does: the block, the kind, the start parameters),
// checked as a submitted job; errors point into the block.
void check_discrepancy_child(const json& job, const std::string& block, const std::string& kind,
                             const JobValidator& validator, std::vector<ValidationError>& errors) {
    json child = job[block];
    child["kind"] = kind;
    child["parameters"] = job.contains("parameters") ? job["parameters"] : json("meidani2017-hdpe");
    for (auto& e : validator.check_job(child)) {
        if (e.pointer.rfind("/parameters", 0) == 0 || e.pointer.rfind("/kind", 0) == 0)
            continue;  // the job's own parameters are resolved (and reported) separately
        errors.push_back({"/" + block + e.pointer, e.message});
    }
}

}  // namespace

std::vector<ValidationError> complete_and_check_at_submission(json& job, const JobValidator& validator) {
    std::vector<ValidationError> errors;
    const std::string kind = job.value("kind", "");
    if (kind == "sweep") {
        check_sweep_grid(job, errors);
    } else if (kind == "discrepancy") {
        job = analysis::discrepancy_spec_with_defaults(job);
        for (const char* k : {"tensile", "puncture"}) {
            check_discrepancy_child(job, k, k, validator, errors);
            const std::string fk = std::string("fit_") + k;
            if (job.contains(fk)) check_discrepancy_child(job, fk, k, validator, errors);
        }
    }
    return errors;
}

}  // namespace gmdem::server
