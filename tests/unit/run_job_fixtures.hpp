#pragma once
// Small tensile jobs run through gmdem::io::run_job, for tests of whole-test trends.
#include <nlohmann/json.hpp>

#include "engine/io/job_runner.hpp"

namespace gmdem::testing {

// A 3 mm x 12 mm one-layer strip with the paper's Table 3 parameters, pulled to failure at 2 m/s
// (the numerical-speed convergence of this strip is flat from 0.25 to 8 m/s).
inline nlohmann::json small_tensile_job(double E_Pa = 3e9, double C_Pa = 1e9, double angle_deg = 0) {
    return {{"kind", "tensile"},
            {"parameters",
             {{"inline",
               {{"particle_modulus_Pa", E_Pa},
                {"density_kg_m3", 940},
                {"stiffness_ratio", 0.3},
                {"normal_cohesion_Pa", C_Pa},
                {"shear_cohesion_Pa", C_Pa}}}}},
            {"specimen",
             {{"shape", "rectangle"},
              {"width_mm", 3},
              {"length_mm", 12},
              {"grip_length_mm", 2},
              {"lattice_angle_deg", angle_deg}}},
            {"loading", {{"numerical_speed_mm_s", 2000}, {"max_strain", 0.8}}}};
}

inline nlohmann::json run_summary(const nlohmann::json& job) {
    return io::run_job(job, io::RunContext{}).summary;
}

}  // namespace gmdem::testing
