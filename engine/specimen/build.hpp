#pragma once
// Entry point of the specimen generators: a job's "specimen" object -> a Specimen (SI units).
#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/specimen/specimen.hpp"

namespace gmdem::specimen {

// job_kind: "tensile" | "puncture"; specimen_json: the job's "specimen" object (defaults of
// schemas/README.md). Shapes: astm-d6693-iv, paper-block-d6693, rectangle (tensile), astm-d4833-disc
// (puncture). Throws std::invalid_argument naming the field, e.g.
// "specimen.shape: 'astm-d4833-disc' is a puncture specimen".
Specimen build_specimen(const std::string& job_kind, const nlohmann::json& specimen_json);

// Cheap estimate of the sphere count (outline area / hexagonal cell area x layers), for input limits;
// validates the input like build_specimen (same exceptions) but builds nothing.
std::size_t estimate_particle_count(const std::string& job_kind, const nlohmann::json& specimen_json);

}  // namespace gmdem::specimen
