#pragma once
// What the discrepancy tests share: the reduced specimen (a 3 mm x 8 mm strip of one 0.3 mm layer, ~290
// spheres, a tenth of a second per run) and the in-process analysis.
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/discrepancy.hpp"
#include "engine/analysis/test_simulation.hpp"
#include "engine/io/parameter_resolution.hpp"
#include "engine/io/schema_validator.hpp"

namespace gmdem::testing {

inline nlohmann::json small_strip_template() {
    return nlohmann::json::parse(R"({
      "specimen": {"shape": "rectangle", "sphere_diameter_mm": 0.3, "layers": 1, "width_mm": 3, "length_mm": 8,
                   "grip_length_mm": 1},
      "loading": {"numerical_speed_mm_s": 2000, "stop_force_fraction": 0.1, "max_strain": 0.3},
      "numerics": {"threads": 1, "timestep_safety": 0.7}
    })");
}

inline nlohmann::json discrepancy_job(const nlohmann::json& dataset) {
    return {{"kind", "discrepancy"}, {"dataset", {{"inline", dataset}}}, {"tensile", small_strip_template()}};
}

inline analysis::DiscrepancyOutcome run_discrepancy_in_process(const nlohmann::json& job) {
    static const auto registry = std::make_shared<io::SchemaRegistry>(
        io::SchemaRegistry::load(std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas"));
    const auto prepare = analysis::make_child_preparer(
        registry.get(), io::directory_parameter_sets(registry->dir() / "parameter-sets", registry.get()));
    analysis::InProcessRunnerOptions o;
    o.threads = 1;
    return analysis::run_discrepancy(job, prepare, analysis::in_process_curve_runner(o));
}

// The effects a report names (its kept findings), in order.
inline std::vector<std::string> named_effects(const nlohmann::json& report) {
    std::vector<std::string> out;
    for (const auto& f : report["findings"]) out.push_back(f["effect"].get<std::string>());
    return out;
}

}  // namespace gmdem::testing
