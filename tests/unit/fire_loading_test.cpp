// FIRE incremental loading (engine/protocol/incremental_loading.hpp) on the small strip: the same peak as
// plain damped dynamic loading at 2 m/s (this strip's speed convergence is flat from 0.25 to 8 m/s) within
// 1 %, in fewer steps, with the quasi-static check true; and the job options' errors.
#include <gtest/gtest.h>

#include <fstream>

#include "engine/io/job_runner.hpp"
#include "engine/io/job_settings.hpp"
#include "engine/io/schema_validator.hpp"
#include "engine/io/semantic_checks.hpp"
#include "run_job_fixtures.hpp"

using gmdem::testing::run_summary;
using gmdem::testing::small_tensile_job;

namespace {

nlohmann::json fire_job() {
    auto job = small_tensile_job();
    job["loading"]["method"] = "fire";
    return job;
}

}  // namespace

TEST(FireLoading, SmallStripReachesTheDynamicPeakInFewerSteps) {
    const auto plain = run_summary(small_tensile_job());
    const auto fire = run_summary(fire_job());
    const double f_plain = plain["peak_force_N"].get<double>(), f_fire = fire["peak_force_N"].get<double>();
    EXPECT_NEAR(f_fire / f_plain, 1.0, 0.01) << "plain " << f_plain << " N, fire " << f_fire << " N";
    EXPECT_LT(fire["steps_to_peak"].get<double>(), plain["steps_to_peak"].get<double>());
    EXPECT_TRUE(fire["quasi_static"]["passed"].get<bool>()) << fire["quasi_static"].dump();
    EXPECT_EQ(fire["quasi_static"]["method"], "fire");
    EXPECT_EQ(fire["fire"]["unconverged_increments"].get<int>(), 0);
    // Past the peak the strip gives way inside a relaxation, which then ends there instead of following the
    // cascade to the iteration limit: the failure takes fewer steps than one full relaxation allows.
    EXPECT_GE(fire["fire"]["gave_way_increments"].get<int>(), 1);
    EXPECT_LT(fire["steps"].get<double>() - fire["steps_to_peak"].get<double>(),
              fire["fire"]["max_iterations"].get<double>());
    EXPECT_GT(fire["broken_bonds"].get<double>(), 0);
    EXPECT_EQ(fire["stop_reason"], plain["stop_reason"]);
}

// Bonds on Jeon & Yoo's curved pre-yield branch (elastoplastic, n = 3) break at their yield elongation
// while their force flattens towards the strength; the increments follow the elongation's progress to that
// break (bond_law_elastoplastic.hpp's utilization), so the last equilibrium before the first breakage lies
// within 0.5 % of the travel of it. (With the force ratio the increments grew 4-fold near the peak, on
// utilization changes the size of the equilibria's tolerance, and the break came a full increment, 0.015
// strain on the Type IV, 15 % of the travel, past the last equilibrium.)
// The case: the 1-layer Type IV with the parameters a discrepancy fit of the synthetic pre-yield data reached
// (tests/synthetic: E_i 0.26 GPa, Cn = Cs 51 MPa, n 3.15), about 1.5 s.
TEST(FireLoading, CurvedPreYieldBondsBreakCloseToTheLastEquilibrium) {
    nlohmann::json job = {{"kind", "tensile"},
                          {"parameters",
                           {{"inline",
                             {{"bond_law", "elastoplastic"},
                              {"nonlinearity_exponent", 3.15},
                              {"particle_modulus_Pa", 2.614e8},
                              {"normal_cohesion_Pa", 5.096e7},
                              {"shear_cohesion_Pa", 5.096e7},
                              {"density_kg_m3", 940},
                              {"stiffness_ratio", 0.3}}}}},
                          {"specimen",
                           {{"shape", "astm-d6693-iv"},
                            {"sphere_diameter_mm", 0.3},
                            {"layers", 1},
                            {"nominal_thickness_mm", 0.3},
                            {"grip_length_modeled_mm", 2.5}}},
                          {"loading",
                           {{"method", "fire"},
                            {"numerical_speed_mm_s", 4000},
                            {"stop_force_fraction", 0.3},
                            {"max_strain", 0.6}}}};
    const auto out = gmdem::io::run_job(job, gmdem::io::RunContext{});
    const auto& cols = out.curve["columns"];
    const auto col = [&](const std::string& name) {
        for (std::size_t j = 0; j < cols.size(); ++j)
            if (cols[j] == name) return j;
        throw std::runtime_error("no column " + name);
    };
    const std::size_t jd = col("displacement_mm"), jb = col("broken_bonds");
    double last_intact_mm = -1, first_broken_mm = -1;
    for (const auto& row : out.curve["rows"]) {
        if (row[jb].get<double>() == 0)
            last_intact_mm = row[jd].get<double>();
        else if (first_broken_mm < 0)
            first_broken_mm = row[jd].get<double>();
    }
    ASSERT_GT(last_intact_mm, 0);
    ASSERT_GT(first_broken_mm, last_intact_mm) << "the strip must break";
    EXPECT_LE(first_broken_mm - last_intact_mm, 0.005 * last_intact_mm)
        << "last intact equilibrium at " << last_intact_mm << " mm, first breakage at " << first_broken_mm
        << " mm";
}

TEST(FireLoading, BadOptionsAreNamed) {
    auto expect_error = [](nlohmann::json job, const std::string& field) {
        job["parameters"] = small_tensile_job()["parameters"];
        try {
            (void)gmdem::io::parse_job_settings(job);
            ADD_FAILURE() << "no error for " << field;
        } catch (const gmdem::io::JobError& e) {
            EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
        }
    };
    auto job = fire_job();
    job["loading"]["method"] = "static";
    expect_error(job, "/loading/method");
    job = fire_job();
    job["loading"]["fire_increment_mm"] = 0.01;
    job["loading"]["fire_elastic_increment_mm"] = 0.005;
    expect_error(job, "/loading/fire_elastic_increment_mm");
    job = fire_job();
    job["loading"]["fire_force_tolerance"] = 0;
    expect_error(job, "/loading/fire_force_tolerance");
    job = fire_job();
    job["loading"]["fire_sphere_force_tolerance"] = 1;
    expect_error(job, "/loading/fire_sphere_force_tolerance");
    job = fire_job();
    job["loading"]["fire_increment_mm"] = -1;
    expect_error(job, "/loading/fire_increment_mm");
}

TEST(FireLoading, SchemaAcceptsTheOptionsAndRejectsBadOnes) {
    const auto registry =
        gmdem::io::SchemaRegistry::load(std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas");
    for (const char* example : {"paper-tensile-1layer", "paper-puncture-1layer"}) {
        std::ifstream in(std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas" / "examples" /
                         (std::string(example) + ".json"));
        auto job = nlohmann::json::parse(in);
        job["loading"]["method"] = "fire";
        job["loading"]["fire_increment_mm"] = 0.005;
        job["loading"]["fire_min_increment_mm"] = 1e-5;
        job["loading"]["fire_elastic_increment_mm"] = 0.5;
        job["loading"]["fire_force_tolerance"] = 1e-4;
        job["loading"]["fire_sphere_force_tolerance"] = 1e-3;
        job["loading"]["fire_max_iterations"] = 20000;
        EXPECT_TRUE(registry.validate("job", job).empty()) << example;
        EXPECT_TRUE(gmdem::io::semantic_check_job(job, {}).empty()) << example;
        auto bad = job;
        bad["loading"]["method"] = "static";
        EXPECT_FALSE(registry.validate("job", bad).empty());
        bad = job;
        bad["loading"]["fire_force_tolerance"] = 1.5;
        EXPECT_FALSE(registry.validate("job", bad).empty());
        bad = job;
        bad["loading"]["fire_sphere_force_tolerance"] = 0;
        EXPECT_FALSE(registry.validate("job", bad).empty());
        bad = job;
        bad["loading"]["fire_elastic_increment_mm"] =
            0.001;  // below fire_increment_mm: the schema cannot tell
        EXPECT_TRUE(registry.validate("job", bad).empty());
        const auto errors = gmdem::io::semantic_check_job(bad, {});
        ASSERT_EQ(errors.size(), 1u);
        EXPECT_EQ(errors[0].pointer, "/loading/fire_elastic_increment_mm");
        bad = job;
        bad["loading"]["adaptive_speed"] = true;
        const auto adaptive = gmdem::io::semantic_check_job(bad, {});
        ASSERT_EQ(adaptive.size(), 1u);
        EXPECT_EQ(adaptive[0].pointer, "/loading/adaptive_speed");
    }
}

TEST(FireLoading, CancelStopsTheRun) {
    std::atomic<bool> cancel{true};
    gmdem::io::RunContext ctx;
    ctx.cancel = &cancel;
    EXPECT_THROW(gmdem::io::run_job(fire_job(), ctx), gmdem::io::JobCancelled);
}
