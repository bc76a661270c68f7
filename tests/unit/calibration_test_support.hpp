#pragma once
// Shared by the calibration tests: a fake ChildRunner with an analytic response, and the offline preparer.
#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/child_runner.hpp"
#include "engine/io/parameter_resolution.hpp"
#include "engine/io/schema_validator.hpp"

namespace gmdem::testing {

inline const std::filesystem::path kSchemaDir = std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas";

inline const io::SchemaRegistry& schema_registry() {
    static const io::SchemaRegistry r = io::SchemaRegistry::load(kSchemaDir);
    return r;
}

inline analysis::ChildPreparer offline_preparer() {
    return analysis::make_child_preparer(
        &schema_registry(), io::directory_parameter_sets(kSchemaDir / "parameter-sets", &schema_registry()));
}

// An analytic sheet: modulus = k E^0.93 (1 + 0.03 Cn), peak = c Cn^0.96 (1 + 0.02 E) (E, Cn in GPa), linear
// up to the peak (so the secant equals the initial modulus), thickness 0.3 mm, width 3 mm.
struct AnalyticSheet {
    double k_MPa = 40, c_kN_per_m = 10, puncture_N_per_GPa = 30;
    double modulus_exponent = 0.93, peak_exponent = 0.96;
    double thickness_mm = 0.3, width_mm = 3;
    int runs = 0;

    nlohmann::json summary(double E_Pa, double C_Pa, const std::string& kind = "tensile") const {
        const double e = E_Pa / 1e9, c = C_Pa / 1e9;
        const double modulus = k_MPa * std::pow(e, modulus_exponent) * (1 + 0.03 * c);
        const double yield = c_kN_per_m * std::pow(c, peak_exponent) * (1 + 0.02 * e);
        const double elongation = yield / thickness_mm / modulus;
        nlohmann::json s = {{"kind", kind},
                            {"specimen", {{"nominal_thickness_mm", thickness_mm}}},
                            {"steps", 1000},
                            {"wall_seconds", 0.01},
                            {"broken_bonds", 10}};
        if (kind == "tensile") {
            s["peak_force_N"] = yield * width_mm;
            s["yield_strength_kN_per_m"] = yield;
            s["elongation_at_yield"] = elongation;
            s["elongation_at_yield_extensometer"] = 0.8 * elongation;
            s["secant_modulus_MPa"] = modulus;
            s["initial_modulus_MPa"] = modulus;
        } else {
            s["puncture_resistance_N"] = puncture_N_per_GPa * c;
            s["peak_force_N"] = puncture_N_per_GPa * c;
        }
        return s;
    }

    analysis::ChildRunner runner() {
        return [this](const nlohmann::json& job, const std::string&) {
            ++runs;
            const auto& p = job.at("parameters").at("inline");
            return summary(p.at("particle_modulus_Pa").get<double>(),
                           p.at("normal_cohesion_Pa").get<double>(), job.at("kind").get<std::string>());
        };
    }
};

}  // namespace gmdem::testing
