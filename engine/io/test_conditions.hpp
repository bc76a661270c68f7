#pragma once
// The physical test conditions a bond law may read (Material::conditions, engine/core/material.hpp), from a
// job. run_job calls apply_test_conditions once the specimen is built and before make_simulation.
#include <nlohmann/json.hpp>

#include "engine/core/material.hpp"

namespace gmdem::io {

// Lab strain rate of the job's test [1/s], from loading.physical_speed_mm_min (defaults 50 tensile, 300
// puncture), never from the numerical loading speed:
//   tensile:  speed / lab gauge length, the lab gauge length being gauge_length_m / specimen.scale (a reduced
//             specimen is a model of the full-size test, so its rate is the full-size one: 50 mm/min over the
//             33 mm D6693 gauge = 0.025 /s);
//   puncture: speed / span, span = (specimen.opening_diameter_mm - probe.diameter_mm) / 2 (defaults 45 and 8:
//             18.5 mm), the membrane's free span: at a deflection w the membrane strain is about (w/span)^2 /
//             2, whose rate at w ~ span (puncture) is ~ speed / span. An engineering equivalent, not a
//             measurement.
// gauge_length_m: the built specimen's Specimen::gauge_length for tensile jobs; ignored for puncture.
double physical_strain_rate_per_s(const nlohmann::json& job, double gauge_length_m);

// Fills m.conditions: physical_strain_rate_per_s (above), temperature_C from conditions.temperature_C
// (default 23), machine_direction_rad / direction_known from conditions.direction (MD: the MD is the
// specimen's x axis, the pulling axis; XMD: the MD is at 90 degrees; absent: unknown), pulled_along_x for a
// tensile job (a puncture disc has no pulling axis). The references
// (reference_strain_rate_per_s, reference_temperature_C) belong to the parameter set and are left as
// material_from_json set them. Throws JobError for a tensile job without a positive gauge length or a
// puncture span that is not positive.
void apply_test_conditions(Material& m, const nlohmann::json& job, double gauge_length_m);

}  // namespace gmdem::io
