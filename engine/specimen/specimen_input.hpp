#pragma once
// The job's "specimen" object, read with the defaults of schemas/README.md and checked field by field.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace gmdem::specimen {

struct SpecimenInput {
    std::string kind;   // "tensile" | "puncture"
    std::string shape;  // astm-d6693-iv | paper-block-d6693 | rectangle | astm-d4833-disc
    double sphere_diameter_mm = 0.3;
    int layers = 1;
    double lattice_angle_deg = 0;
    double scale = 1.0;
    std::optional<double> nominal_thickness_mm;
    double grip_length_modeled_mm = 2.5;                      // tensile
    double width_mm = 6, length_mm = 40, grip_length_mm = 5;  // rectangle
    double diameter_mm = 50, opening_diameter_mm = 45;        // puncture disc
};

// Throws std::invalid_argument naming the field ("specimen.layers: ...") on a wrong type, a value out of
// the schema's range, an unknown key, a shape of the other kind or inconsistent lengths.
SpecimenInput parse_specimen_input(const std::string& job_kind, const nlohmann::json& specimen_json);

}  // namespace gmdem::specimen
