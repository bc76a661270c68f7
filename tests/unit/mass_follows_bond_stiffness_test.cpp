// mass_follows_bond_stiffness (engine/core/material.hpp): with every bond's stiffness and strength x k and
// every mass x k, Newton's law m a = F(x) holds for the same trajectory with F x k, so a dynamic run is the
// unscaled run with its forces x k (the time step sqrt(m / K) unchanged). Checked on a softening strip, whose
// post-yield path a change of inertia moves, against the reference condition's run scaled by the law's
// factor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/analysis/curve_features.hpp"
#include "engine/analysis/model_extension.hpp"
#include "engine/core/bond_law_anisotropic.hpp"
#include "engine/io/job_runner.hpp"

namespace {

const std::filesystem::path kSchemas = std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas";
constexpr double kRateExponent = 0.03;

// A 3 x 8 mm strip of the elastoplastic rate-dependent law with a softening branch, moved at 2 m/s.
nlohmann::json strip_job(double physical_speed_mm_min, bool mass_follows) {
    std::ifstream in(kSchemas / "parameter-sets" / "meidani2017-hdpe.json");
    nlohmann::json p = nlohmann::json::parse(in)["parameters"];
    // E_i and Cn = Cs as the discrepancy analysis calibrates them on this strip (its generator datasets):
    // a lattice soft enough that 2 m/s excites it.
    p["particle_modulus_Pa"] = 2e8;
    p["normal_cohesion_Pa"] = 5e7;
    p["shear_cohesion_Pa"] = 5e7;
    p["bond_law"] = "elastoplastic+rate-dependent";
    p["yield_fraction"] = 0.8;
    p["hardening_ratio"] = -0.2;
    p["ultimate_plastic_strain"] = 10.0;
    p["rate_exponent_strength"] = kRateExponent;
    p["rate_exponent_stiffness"] = kRateExponent;
    p["reference_strain_rate_per_s"] = 50.0 / 60.0 / 33.0;  // 50 mm/min over D6693's 33 mm gauge
    p["mass_follows_bond_stiffness"] = mass_follows;
    return {{"kind", "tensile"},
            {"parameters", {{"inline", p}}},
            {"specimen",
             {{"shape", "rectangle"},
              {"sphere_diameter_mm", 0.3},
              {"layers", 1},
              {"width_mm", 3},
              {"length_mm", 8},
              {"grip_length_mm", 1}}},
            {"loading",
             {{"numerical_speed_mm_s", 2000},
              {"max_strain", 0.3},
              {"stop_force_fraction", 0.1},
              {"physical_speed_mm_min", physical_speed_mm_min}}},
            {"numerics", {{"threads", 1}}}};
}

using gmdem::analysis::Curve;  // x: strain, y: force [N]
Curve run(const nlohmann::json& job) {
    gmdem::io::RunContext ctx;
    ctx.threads = 1;
    const auto out = gmdem::io::run_job(job, ctx);
    const auto& cols = out.curve["columns"];
    const auto col = [&](const char* name) {
        return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
    };
    Curve c;
    for (const auto& row : out.curve["rows"]) {
        c.x.push_back(row[col("strain")].get<double>());
        c.y.push_back(row[col("force_N")].get<double>());
    }
    return c;
}
// RMS over 60 strains of the common range of (scaled / k - reference), over the reference's peak.
double departure_from_scaled_copy(const Curve& reference, const Curve& scaled, double k) {
    const double top = std::min(reference.x_end(), scaled.x_end());
    const double peak = *std::max_element(reference.y.begin(), reference.y.end());
    double ss = 0;
    for (int i = 1; i <= 60; ++i) {
        const double e = top * i / 60.0;
        const double d = scaled.at(e, false) / k - reference.at(e, false);
        ss += d * d;
    }
    return std::sqrt(ss / 60.0) / peak;
}

}  // namespace

TEST(MassFollowsBondStiffness, ARateScaledDynamicRunIsTheReferenceRunWithItsForcesScaled) {
    const double k = std::pow(100.0, kRateExponent);  // two decades above the reference rate
    const Curve reference = run(strip_job(50, true));
    const Curve fast = run(strip_job(5000, true));
    const double peak_ref = *std::max_element(reference.y.begin(), reference.y.end());
    const double peak_fast = *std::max_element(fast.y.begin(), fast.y.end());
    EXPECT_NEAR(peak_fast / peak_ref, k, 1e-6 * k);
    const double departure = departure_from_scaled_copy(reference, fast, k);
    std::printf("masses x k: departure from the scaled copy %.2e of the peak\n", departure);
    EXPECT_LT(departure, 1e-7);  // round-off
}

TEST(MassFollowsBondStiffness, WithUnscaledMassesTheSameRunChangesItsInertiaAndDepartsFromTheCopy) {
    const double k = std::pow(100.0, kRateExponent);
    const Curve reference = run(strip_job(50, false));
    const Curve fast = run(strip_job(5000, false));
    // The stiffer lattice's waves outrun the same grip speed: a different dynamic path.
    const double departure = departure_from_scaled_copy(reference, fast, k);
    std::printf("unscaled masses: departure from the scaled copy %.2e of the peak\n", departure);
    EXPECT_GT(departure, 1e-3);
}

TEST(MassFollowsBondStiffness, TheFactorIsTheConditionsUniformStiffnessScale) {
    using gmdem::AnisotropicRateDependentElastoplasticLaw;
    gmdem::Material m;
    m.anisotropy_stiffness = 0.1;
    m.anisotropy_form = gmdem::AnisotropyForm::Specimen;
    m.conditions.direction_known = true;
    m.conditions.pulled_along_x = true;
    m.conditions.machine_direction_rad = std::acos(-1.0) / 2;  // pulled across the machine direction: XMD
    m.rate_exponent_stiffness = 0.05;
    m.conditions.reference_strain_rate_per_s = 0.025;
    m.conditions.physical_strain_rate_per_s = 0.25;
    const double f = gmdem::uniform_stiffness_factor<AnisotropicRateDependentElastoplasticLaw>(m);
    EXPECT_NEAR(f, (1.0 - 0.1) * std::pow(10.0, 0.05), 1e-12);
    // The bond form scales each bond by its own direction: no one factor for the masses.
    m.anisotropy_form = gmdem::AnisotropyForm::Bond;
    EXPECT_NEAR(gmdem::uniform_stiffness_factor<AnisotropicRateDependentElastoplasticLaw>(m),
                std::pow(10.0, 0.05), 1e-12);
    EXPECT_EQ(gmdem::uniform_stiffness_factor<gmdem::ElastoplasticLaw>(m), 1.0);
}

TEST(MassFollowsBondStiffness, TheAnalysisLevelScalesTheDensityBesideTheStiffness) {
    const nlohmann::json base = {{"particle_modulus_Pa", 2e8},
                                 {"normal_cohesion_Pa", 5e7},
                                 {"shear_cohesion_Pa", 5e7},
                                 {"density_kg_m3", 940.0}};
    gmdem::analysis::ExtensionContext ctx;
    const auto on = gmdem::analysis::apply_extensions(base, {}, ctx, 1.25);
    EXPECT_DOUBLE_EQ(on["density_kg_m3"].get<double>(), 940.0 * 1.25);
    EXPECT_DOUBLE_EQ(on["particle_modulus_Pa"].get<double>(), 2e8 * 1.25);
    EXPECT_TRUE(on["mass_follows_bond_stiffness"].get<bool>());
    ctx.mass_follows_bond_stiffness = false;
    const auto off = gmdem::analysis::apply_extensions(base, {}, ctx, 1.25);
    EXPECT_DOUBLE_EQ(off["density_kg_m3"].get<double>(), 940.0);
    EXPECT_FALSE(off.contains("mass_follows_bond_stiffness"));
}
