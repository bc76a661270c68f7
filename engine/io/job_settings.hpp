#pragma once
// A validated job's JSON as engine types, with the defaults of schemas/README.md (SI inside).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/material.hpp"
#include "engine/core/simulation.hpp"
#include "engine/protocol/loading.hpp"

namespace gmdem::io {

struct JobSettings {
    std::string kind;  // "tensile" | "puncture"
    Material material;
    SimulationOptions simulation;
    protocol::LoadingOptions loading;  // max_travel_m filled for puncture; tensile uses max_strain
    double max_strain = 0.5;
    std::vector<double> snapshot_strains;
    double physical_speed_mm_min = 0;
};

// Reads job["parameters"]["inline"] (resolved parameters), "loading", "numerics", "probe".
// Throws JobError naming the field when something the schema cannot check is wrong.
JobSettings parse_job_settings(const nlohmann::json& job);

Material material_from_json(const nlohmann::json& parameters);

}  // namespace gmdem::io
