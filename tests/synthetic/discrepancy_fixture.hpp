#pragma once
// What the discrepancy tests share: the reduced specimen (reduced_strip.hpp), the shipped schemas and
// parameter sets, the in-process analysis and reading its report.
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/discrepancy.hpp"
#include "engine/analysis/test_simulation.hpp"
#include "engine/io/parameter_resolution.hpp"
#include "engine/io/schema_validator.hpp"
#include "tests/synthetic/reduced_strip.hpp"

namespace gmdem::testing {

inline nlohmann::json discrepancy_job(const nlohmann::json& dataset) {
    return {{"kind", "discrepancy"}, {"dataset", {{"inline", dataset}}}, {"tensile", small_strip_template()}};
}

// The repository's schemas (loaded once) and its shipped parameter sets.
inline const io::SchemaRegistry& shipped_schemas() {
    static const io::SchemaRegistry registry =
        io::SchemaRegistry::load(std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas");
    return registry;
}
inline io::ParameterSetLookup shipped_parameter_sets() {
    return io::directory_parameter_sets(shipped_schemas().dir() / "parameter-sets", &shipped_schemas());
}

// Child runs in this process, one thread each.
inline analysis::CurveRunner one_thread_runner() {
    analysis::InProcessRunnerOptions o;
    o.threads = 1;
    return analysis::in_process_curve_runner(o);
}

inline analysis::DiscrepancyOutcome run_discrepancy_in_process(const nlohmann::json& job) {
    const auto prepare = analysis::make_child_preparer(&shipped_schemas(), shipped_parameter_sets());
    return analysis::run_discrepancy(job, prepare, one_thread_runner());
}

// The effects a report names (its kept findings), in order.
inline std::vector<std::string> named_effects(const nlohmann::json& report) {
    std::vector<std::string> out;
    for (const auto& f : report["findings"]) out.push_back(f["effect"].get<std::string>());
    return out;
}

// A report's finding for `effect`, or null when it has none.
inline const nlohmann::json& finding(const nlohmann::json& report, const std::string& effect) {
    for (const auto& f : report["findings"])
        if (f["effect"] == effect) return f;
    static const nlohmann::json none;
    return none;
}

}  // namespace gmdem::testing
