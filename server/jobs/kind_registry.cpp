#include "server/jobs/job_kind.hpp"

namespace gmdem::server {

void KindRegistry::add(JobKind kind) {
    const std::string name = kind.name;
    kinds_.insert_or_assign(name, std::move(kind));
}

const JobKind* KindRegistry::find(const std::string& name) const {
    auto it = kinds_.find(name);
    return it == kinds_.end() ? nullptr : &it->second;
}

std::vector<std::string> KindRegistry::names() const {
    std::vector<std::string> out;
    for (const auto& [name, kind] : kinds_) out.push_back(name);
    return out;
}

void register_builtin_kinds(KindRegistry& registry) {
    register_tensile_kind(registry);
    register_puncture_kind(registry);
    register_sweep_kind(registry);
    register_calibration_kind(registry);
    register_discrepancy_kind(registry);
}

}  // namespace gmdem::server
