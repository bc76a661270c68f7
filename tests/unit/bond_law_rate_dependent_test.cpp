// The rate- and temperature-dependent bond (engine/core/bond_law_rate_dependent.hpp) and the test conditions
// it reads (engine/io/test_conditions.hpp), on two bonded spheres: strength and stiffness at strain rate r
// are the base law's times (r / r_ref)^m, the NUMERICAL loading speed changes neither, and a temperature T
// shifts them by 1 + c (T - T_ref).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "engine/core/bond_law_rate_dependent.hpp"
#include "engine/io/job_runner.hpp"
#include "engine/io/job_settings.hpp"
#include "engine/io/test_conditions.hpp"
#include "physics_fixtures.hpp"

using namespace gmdem;
using namespace gmdem::testing;

namespace {

constexpr double kR = 0.15e-3;

struct PullResult {
    double stiffness_N_m = 0;  // force / elongation after 20 steps
    double peak_N = 0;         // largest tension while intact
    double increment_N = 0;    // one step's force increment at the initial stiffness
    bool broke = false;
};

// Pulls B along x at v until the bond breaks; the force of a step is computed before that step's move.
template <class Law>
PullResult pull(const Material& m, double v) {
    SimulationOptions o;
    o.local_damping = 0;
    SimulationImpl<Law, false> sim(m, two_spheres(kR), o);
    sim.set_group_velocity(kMoving, {v, 0, 0});
    PullResult r;
    for (int i = 0; i < 5'000'000; ++i) {
        const double e = sim.particles().x[1] - 2 * kR;
        sim.step();
        if (sim.broken_bonds() > 0) {
            r.broke = true;
            break;
        }
        const double f = -sim.group_force(kMoving).x;
        if (i == 20) r.stiffness_N_m = f / e;
        r.peak_N = std::max(r.peak_N, f);
    }
    r.increment_N = r.stiffness_N_m * v * sim.dt();
    return r;
}

Material rate_material(double m_strength, double m_stiffness, double rate_over_ref) {
    Material m = paper_material();
    m.bond_law = "rate-dependent";
    m.rate_exponent_strength = m_strength;
    m.rate_exponent_stiffness = m_stiffness;
    m.conditions.physical_strain_rate_per_s = rate_over_ref * m.conditions.reference_strain_rate_per_s;
    return m;
}

nlohmann::json tensile_job(double physical_mm_min, double numerical_mm_s) {
    return {
        {"kind", "tensile"},
        {"specimen", {{"shape", "astm-d6693-iv"}}},
        {"loading", {{"physical_speed_mm_min", physical_mm_min}, {"numerical_speed_mm_s", numerical_mm_s}}}};
}

}  // namespace

TEST(RateDependentBond, StrengthAndStiffnessFollowThePowerLaw) {
    const double ms = 0.08, mk = 0.04, x = 100;  // two decades above the reference rate
    const Material m = rate_material(ms, mk, x);
    const PullResult base = pull<CohesiveBrittleLaw<false>>(paper_material(), 0.1);
    const PullResult fast = pull<RateDependentBrittleLaw>(m, 0.1);
    ASSERT_TRUE(base.broke && fast.broke);
    const double fn_max = paper_material().normal_cohesion_Pa * kR * kR;
    EXPECT_NEAR(fast.stiffness_N_m, base.stiffness_N_m * std::pow(x, mk), 1e-9 * base.stiffness_N_m);
    EXPECT_NEAR(fast.peak_N, fn_max * std::pow(x, ms), 1.01 * fast.increment_N);  // Cn A (r / r_ref)^m
    EXPECT_NEAR(base.peak_N, fn_max, 1.01 * base.increment_N);
}

TEST(RateDependentBond, NumericalSpeedDoesNotChangeIt) {
    // The same lab test simulated at two numerical speeds: the conditions, the bond constants and the break
    // force are the same (the break force to within one step's force increment, the only trace of the speed).
    Material m = rate_material(0.1, 0.05, 1);
    Material slow = m, fast = m;
    io::apply_test_conditions(slow, tensile_job(500, 50), 33e-3);
    io::apply_test_conditions(fast, tensile_job(500, 2000), 33e-3);
    EXPECT_EQ(slow.conditions.physical_strain_rate_per_s, fast.conditions.physical_strain_rate_per_s);
    EXPECT_DOUBLE_EQ(slow.conditions.physical_strain_rate_per_s,
                     500e-3 / 60 / 33e-3);  // 10 x D6693's 50 mm/min
    const auto cs = RateDependentBrittleLaw::constants(slow, kR, kR, {1, 0, 0});
    const auto cf = RateDependentBrittleLaw::constants(fast, kR, kR, {1, 0, 0});
    EXPECT_TRUE(cs == cf);
    const double x = (500e-3 / 60 / 33e-3) / m.conditions.reference_strain_rate_per_s;
    const double expected = paper_material().normal_cohesion_Pa * kR * kR * std::pow(x, 0.1);
    const PullResult a = pull<RateDependentBrittleLaw>(slow, 0.02);
    const PullResult b = pull<RateDependentBrittleLaw>(fast, 0.2);
    ASSERT_TRUE(a.broke && b.broke);
    EXPECT_NEAR(a.peak_N, expected, 1.01 * a.increment_N);
    EXPECT_NEAR(b.peak_N, expected, 1.01 * b.increment_N);
    EXPECT_NEAR(a.peak_N, b.peak_N, 1.01 * b.increment_N);
    EXPECT_DOUBLE_EQ(a.stiffness_N_m, b.stiffness_N_m);
}

TEST(RateDependentBond, TemperatureShiftsStrengthAndStiffnessLinearly) {
    Material m = rate_material(0.05, 0.05, 1);  // at the reference rate: the rate factor is 1
    m.temperature_coefficient_strength_per_C = -0.008;
    m.temperature_coefficient_stiffness_per_C = -0.01;
    m.conditions.temperature_C = 43;  // 20 C above the reference
    const PullResult base = pull<CohesiveBrittleLaw<false>>(paper_material(), 0.1);
    const PullResult warm = pull<RateDependentBrittleLaw>(m, 0.1);
    ASSERT_TRUE(warm.broke);
    const double fn_max = paper_material().normal_cohesion_Pa * kR * kR;
    EXPECT_NEAR(warm.peak_N, fn_max * (1 - 0.008 * 20), 1.01 * warm.increment_N);
    EXPECT_NEAR(warm.stiffness_N_m, base.stiffness_N_m * (1 - 0.01 * 20), 1e-9 * base.stiffness_N_m);
    m.conditions.temperature_C = 23 + 1 / 0.01 + 1;  // the stiffness factor would be negative
    EXPECT_THROW(RateDependentBrittleLaw::constants(m, kR, kR, {1, 0, 0}), std::invalid_argument);
}

TEST(RateDependentBond, ReferenceOrUnknownConditionsAreThePapersLaw) {
    const auto base = CohesiveBrittleLaw<false>::constants(paper_material(), kR, kR, {1, 0, 0});
    EXPECT_TRUE(RateDependentBrittleLaw::constants(rate_material(0.1, 0.1, 1), kR, kR, {1, 0, 0}) == base);
    EXPECT_TRUE(RateDependentBrittleLaw::constants(rate_material(0.1, 0.1, 0), kR, kR, {1, 0, 0}) == base);
}

TEST(RateDependentBond, ElastoplasticYieldForceScalesWithRate) {
    Material m = rate_material(0.06, 0.0, 1000);
    m.bond_law = "elastoplastic+rate-dependent";
    m.yield_fraction = 0.5;
    m.ultimate_plastic_strain = 0.5;
    const auto c = RateDependentElastoplasticLaw::constants(m, kR, kR, {1, 0, 0});
    const double fy = 0.5 * m.normal_cohesion_Pa * kR * kR * std::pow(1000.0, 0.06);
    EXPECT_NEAR(c.fy, fy, 1e-12 * fy);
    // The bond yields there: the plateau of a perfectly plastic bond is Fy.
    const PullResult r = pull<RateDependentElastoplasticLaw>(m, 0.1);
    EXPECT_TRUE(r.broke);
    EXPECT_NEAR(r.peak_N, fy, 1e-9 * fy);
}

TEST(TestConditions, TensileRateIsOnTheFullSizeGaugeLength) {
    Material m = paper_material();
    io::apply_test_conditions(m, tensile_job(50, 500), 33e-3);
    // About 0.025 /s (docs/hdpe-facts.md).
    EXPECT_NEAR(m.conditions.physical_strain_rate_per_s, 0.0252525, 1e-6);
    // A quarter-scale specimen models the same lab test: same rate.
    nlohmann::json job = tensile_job(50, 500);
    job["specimen"]["scale"] = 0.25;
    Material q = paper_material();
    io::apply_test_conditions(q, job, 0.25 * 33e-3);
    EXPECT_DOUBLE_EQ(q.conditions.physical_strain_rate_per_s, m.conditions.physical_strain_rate_per_s);
    EXPECT_FALSE(m.conditions.direction_known);
    EXPECT_EQ(m.conditions.temperature_C, 23);
    EXPECT_THROW(io::apply_test_conditions(m, tensile_job(50, 500), 0), io::JobError);
}

TEST(TestConditions, PunctureRateIsSpeedOverTheFreeSpan) {
    nlohmann::json job = {{"kind", "puncture"}, {"specimen", {{"shape", "astm-d4833-disc"}}}};
    Material m = paper_material();
    io::apply_test_conditions(m, job, 0);
    EXPECT_DOUBLE_EQ(m.conditions.physical_strain_rate_per_s,
                     300e-3 / 60 / 18.5e-3);  // 300 mm/min, (45 - 8) / 2
    job["loading"]["physical_speed_mm_min"] = 30;
    job["probe"]["diameter_mm"] = 5;
    io::apply_test_conditions(m, job, 0);
    EXPECT_DOUBLE_EQ(m.conditions.physical_strain_rate_per_s, 30e-3 / 60 / 20e-3);
}

TEST(TestConditions, TemperatureAndDirection) {
    nlohmann::json job = tensile_job(50, 500);
    job["conditions"] = {{"temperature_C", 40}, {"direction", "XMD"}};
    Material m = paper_material();
    io::apply_test_conditions(m, job, 33e-3);
    EXPECT_EQ(m.conditions.temperature_C, 40);
    EXPECT_TRUE(m.conditions.direction_known);
    EXPECT_DOUBLE_EQ(m.conditions.machine_direction_rad, std::acos(-1.0) / 2);
    job["conditions"]["direction"] = "MD";
    io::apply_test_conditions(m, job, 33e-3);
    EXPECT_TRUE(m.conditions.direction_known);
    EXPECT_EQ(m.conditions.machine_direction_rad, 0);
    EXPECT_TRUE(m.conditions.pulled_along_x);
    // A puncture disc with a direction keeps it (a fabric can read it) but has no pulling axis.
    nlohmann::json disc = {{"kind", "puncture"},
                           {"specimen", {{"shape", "astm-d4833-disc"}}},
                           {"conditions", {{"direction", "XMD"}}}};
    io::apply_test_conditions(m, disc, 0);
    EXPECT_TRUE(m.conditions.direction_known);
    EXPECT_FALSE(m.conditions.pulled_along_x);
}

TEST(TestConditions, MaterialFromJsonReadsTheExtensionParameters) {
    const nlohmann::json p = {{"bond_law", "elastoplastic+rate-dependent"},
                              {"particle_modulus_Pa", 3e9},
                              {"density_kg_m3", 940},
                              {"normal_cohesion_Pa", 1e9},
                              {"shear_cohesion_Pa", 1e9},
                              {"yield_fraction", 0.6},
                              {"hardening_ratio", -0.1},
                              {"ultimate_plastic_strain", 2.0},
                              {"nonlinearity_exponent", 4},
                              {"rate_exponent_strength", 0.05},
                              {"rate_exponent_stiffness", 0.03},
                              {"reference_strain_rate_per_s", 0.01},
                              {"temperature_coefficient_strength_per_C", -0.007},
                              {"reference_temperature_C", 20}};
    const Material m = io::material_from_json(p);
    EXPECT_EQ(m.bond_law, "elastoplastic+rate-dependent");
    EXPECT_EQ(m.yield_fraction, 0.6);
    EXPECT_EQ(m.hardening_ratio, -0.1);
    EXPECT_EQ(m.ultimate_plastic_strain, 2.0);
    EXPECT_EQ(m.nonlinearity_exponent, 4);
    EXPECT_EQ(m.rate_exponent_strength, 0.05);
    EXPECT_EQ(m.rate_exponent_stiffness, 0.03);
    EXPECT_EQ(m.conditions.reference_strain_rate_per_s, 0.01);
    EXPECT_EQ(m.temperature_coefficient_strength_per_C, -0.007);
    EXPECT_EQ(m.conditions.reference_temperature_C, 20);
    EXPECT_EQ(m.anisotropy_stiffness, 0);
    nlohmann::json bad = p;
    bad["hardening_ratio"] = 1.0;
    EXPECT_THROW(io::material_from_json(bad), io::JobError);
    // Every registered law builds a simulation under its own name.
    for (const std::string name :
         {"elastoplastic", "rate-dependent", "anisotropic", "elastoplastic+rate-dependent",
          "elastoplastic+anisotropic", "rate-dependent+anisotropic",
          "elastoplastic+rate-dependent+anisotropic"}) {
        Material mm = m;
        mm.bond_law = name;
        EXPECT_EQ(make_simulation(mm, two_spheres(kR), {})->law_name(), name);
    }
}
