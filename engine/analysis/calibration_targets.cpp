#include "engine/analysis/calibration_targets.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/analysis/number_text.hpp"

namespace gmdem::analysis {

namespace {

using nlohmann::json;

double positive(const json& t, const char* key) {
    if (!t.contains(key))
        throw std::invalid_argument(std::string("/targets/") + key + ": required key is missing");
    const json& v = t.at(key);
    if (!v.is_number() || !(v.get<double>() > 0) || !std::isfinite(v.get<double>()))
        throw std::invalid_argument(std::string("/targets/") + key + ": must be a number > 0");
    return v.get<double>();
}

std::string choice(const json& t, const char* key, const std::string& fallback, const char* a,
                   const char* b) {
    if (!t.contains(key)) return fallback;
    if (!t.at(key).is_string() || (t.at(key) != a && t.at(key) != b))
        throw std::invalid_argument(std::string("/targets/") + key + ": must be \"" + a + "\" or \"" + b +
                                    "\"");
    return t.at(key).get<std::string>();
}

double metric(const json& s, const char* key) {
    if (!s.is_object() || !s.contains(key) || !s.at(key).is_number())
        throw std::invalid_argument(std::string("the child's summary has no ") + key);
    return s.at(key).get<double>();
}

}  // namespace

CalibrationTargets parse_calibration_targets(const json& t) {
    if (!t.is_object()) throw std::invalid_argument("/targets: must be an object");
    CalibrationTargets out;
    out.yield_strength_kN_per_m = positive(t, "yield_strength_kN_per_m");
    out.elongation_at_yield = positive(t, "elongation_at_yield");
    out.thickness_mm = positive(t, "thickness_mm");
    if (t.contains("modulus_MPa") && !t.at("modulus_MPa").is_null())
        out.modulus_MPa = positive(t, "modulus_MPa");
    if (t.contains("puncture_resistance_N") && !t.at("puncture_resistance_N").is_null())
        out.puncture_resistance_N = positive(t, "puncture_resistance_N");
    out.strain_definition = choice(t, "strain_definition", "d6693-grip", "d6693-grip", "gauge-marks");
    out.thickness_scaling = choice(t, "thickness_scaling", "proportional", "proportional", "none");
    out.modulus_definition = choice(t, "modulus_definition", "initial", "initial", "secant");
    return out;
}

SpecimenTargets specimen_targets(const CalibrationTargets& t, double specimen_thickness_mm) {
    if (!(specimen_thickness_mm > 0))
        throw std::invalid_argument("the specimen's nominal thickness is not positive");
    SpecimenTargets st;
    st.specimen_thickness_mm = specimen_thickness_mm;
    st.thickness_factor =
        t.thickness_scaling == "proportional" ? specimen_thickness_mm / t.thickness_mm : 1.0;
    st.yield_strength_kN_per_m = t.yield_strength_kN_per_m * st.thickness_factor;
    st.elongation_at_yield = t.elongation_at_yield;
    std::string note;
    if (t.thickness_scaling == "proportional")
        note = "thickness scaling proportional: the " + num(specimen_thickness_mm) +
               " mm specimen stands for a slice of the " + num(t.thickness_mm) +
               " mm sheet, so forces and forces per width are multiplied by " + num(st.thickness_factor) +
               " (yield strength " + num(t.yield_strength_kN_per_m) + " -> " +
               num(st.yield_strength_kN_per_m) + " kN/m); stresses, moduli and strains are not scaled. ";
    else
        note = "thickness scaling none: the " + num(specimen_thickness_mm) +
               " mm specimen is compared with the " + num(t.thickness_mm) + " mm sheet's values as given. ";
    if (t.modulus_MPa) {
        st.modulus_MPa = *t.modulus_MPa;
        st.modulus_metric = t.modulus_definition;
        note += "Stiffness calibrated to the given modulus " + num(st.modulus_MPa) + " MPa (" +
                (st.modulus_metric == "initial" ? std::string("initial tangent over the first 1 % strain")
                                                : std::string("secant to the yield point")) +
                ").";
    } else {
        st.modulus_from_secant = true;
        st.modulus_metric = "secant";
        st.modulus_MPa = st.yield_strength_kN_per_m / specimen_thickness_mm / t.elongation_at_yield;
        note +=
            "No modulus given: the stiffness is calibrated to the secant that joins the origin to the yield "
            "point, "
            "yield strength / thickness / elongation at yield = " +
            num(st.yield_strength_kN_per_m) + " kN/m / " + num(specimen_thickness_mm) + " mm / " +
            num(t.elongation_at_yield) + " = " + num(st.modulus_MPa) +
            " MPa, as a linear-brittle model must (its curve is straight up to the peak, so matching that "
            "secant "
            "and the yield strength also matches the elongation at yield).";
    }
    st.note = note;
    return st;
}

std::optional<double> puncture_target_N(const CalibrationTargets& t, double specimen_thickness_mm) {
    if (!t.puncture_resistance_N) return std::nullopt;
    const double f = t.thickness_scaling == "proportional" ? specimen_thickness_mm / t.thickness_mm : 1.0;
    return *t.puncture_resistance_N * f;
}

double summary_thickness_mm(const json& summary) {
    if (summary.is_object() && summary.contains("specimen") && summary["specimen"].is_object() &&
        summary["specimen"].contains("nominal_thickness_mm") &&
        summary["specimen"]["nominal_thickness_mm"].is_number())
        return summary["specimen"]["nominal_thickness_mm"].get<double>();
    throw std::invalid_argument("the child's summary has no specimen.nominal_thickness_mm");
}

TensileResponse tensile_response(const json& s, const CalibrationTargets& t, const SpecimenTargets& st) {
    TensileResponse r;
    r.yield_strength_kN_per_m = metric(s, "yield_strength_kN_per_m");
    const double grip = metric(s, "elongation_at_yield");
    const bool marks = t.strain_definition == "gauge-marks";
    r.elongation_at_yield = marks ? metric(s, "elongation_at_yield_extensometer") : grip;
    if (st.modulus_metric == "secant") {
        r.modulus_MPa = r.elongation_at_yield > 0
                            ? r.yield_strength_kN_per_m / st.specimen_thickness_mm / r.elongation_at_yield
                            : 0.0;
    } else {
        const double initial = metric(s, "initial_modulus_MPa");
        // Gauge marks: the initial tangent on grip strain, rescaled by the ratio of the two strains at yield.
        r.modulus_MPa =
            marks ? (r.elongation_at_yield > 0 ? initial * grip / r.elongation_at_yield : 0.0) : initial;
    }
    return r;
}

}  // namespace gmdem::analysis
