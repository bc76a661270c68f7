// Defaults for omitted micro-parameters (schemas/parameters.schema.json records the same values).
#include "engine/io/job_runner.hpp"

namespace gmdem::io {

nlohmann::json complete_parameters(const nlohmann::json& parameters) {
    nlohmann::json out = {
        {"bond_law", "cohesive-brittle"},
        {"friction_angle_deg", 0.0},
        {"stiffness_ratio", 0.3},
        {"adhesion_area", "yade"},
        {"avoid_granular_ratcheting", true},
        {"rotations", false},
        {"moment_transfer", false},
        {"rolling_stiffness_beta", 0.0},
        {"twisting_stiffness_beta", 0.0},
    };
    for (const auto& [key, value] : parameters.items()) out[key] = value;
    return out;
}

}  // namespace gmdem::io
