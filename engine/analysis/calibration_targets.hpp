#pragma once
// What a calibration aims at (the paper's Table 2: index-test values of a real sheet) and how a child's
// summary is measured against it.
//
// Thickness scaling: the targets describe a sheet of thickness_mm; the tensile (and puncture) specimen
// that stands for it may be thinner (one 0.3 mm layer for a 1.5 mm sheet). "proportional" (default): the
// specimen is a slice of the sheet, so forces per width and forces scale with t_specimen / t_sheet while
// stresses, moduli and strains do not (22 kN/m on 1.5 mm -> 4.4 kN/m on 0.3 mm; 480 N -> 96 N, the
// paper's Table 5). "none": the targets are compared as given (the paper's Table 4 compares its 0.3 mm
// specimen with 22 kN/m directly).
//
// Modulus: modulus_MPa given -> matched by the initial modulus (least-squares tangent over the first 1 %
// strain; modulus_definition "initial", the default) or by the secant to the yield point ("secant").
// Not given -> the secant from the origin to the yield point, target = yield strength / specimen
// thickness / elongation at yield, as a linear-brittle model must (the result says so).
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace gmdem::analysis {

struct CalibrationTargets {
    double yield_strength_kN_per_m = 0;
    double elongation_at_yield = 0;  // strain (0.12 = 12 %)
    std::optional<double> modulus_MPa;
    std::optional<double> puncture_resistance_N;
    double thickness_mm = 0;                         // the sheet's
    std::string strain_definition = "d6693-grip";    // "d6693-grip" | "gauge-marks"
    std::string thickness_scaling = "proportional";  // "proportional" | "none"
    std::string modulus_definition = "initial";      // "initial" | "secant" (only read with modulus_MPa)
};

// Throws std::invalid_argument naming the key for a missing or non-positive number or an unknown option.
CalibrationTargets parse_calibration_targets(const nlohmann::json& targets);

// The targets the tensile specimen must reach.
struct SpecimenTargets {
    double specimen_thickness_mm = 0;
    double thickness_factor = 1;         // what forces and forces per width are multiplied by
    double yield_strength_kN_per_m = 0;  // scaled
    double elongation_at_yield = 0;
    double modulus_MPa = 0;            // given, or the derived secant
    std::string modulus_metric;        // "initial" | "secant"
    bool modulus_from_secant = false;  // true when no modulus was given
    std::string note;                  // the scaling and modulus choice in words
};
SpecimenTargets specimen_targets(const CalibrationTargets& t, double specimen_thickness_mm);

// The puncture target for a puncture specimen of that nominal thickness (nullopt when none was given).
std::optional<double> puncture_target_N(const CalibrationTargets& t, double specimen_thickness_mm);

// A tensile summary's values in the targets' terms (strain definition, modulus metric).
struct TensileResponse {
    double modulus_MPa = 0;
    double yield_strength_kN_per_m = 0;
    double elongation_at_yield = 0;
};
// Throws std::invalid_argument when the summary lacks a metric it needs.
TensileResponse tensile_response(const nlohmann::json& summary, const CalibrationTargets& t,
                                 const SpecimenTargets& st);

// The nominal thickness a child's summary reports (summary.specimen.nominal_thickness_mm).
double summary_thickness_mm(const nlohmann::json& summary);

}  // namespace gmdem::analysis
