#pragma once
// Synthetic "measured" HDPE index-test data for the discrepancy tests (docs/discrepancy.md). Independent of
// the DEM engine on purpose: an analytic tensile law, so the analysis is tested against effects it cannot see
// the source of. Every effect can be switched off; with all off the curve is the paper's model shape,
// linear to a brittle break.
//
// Force per width F(e) at strain e, for a test at speed v, temperature T, direction dir:
//   F = f_cond * Fy * g(e / ey)
//   pre-yield (x = e / ey <= 1):  g = 1 - (1 - x)^n            (Jeon & Yoo 1997; n = 1: linear)
//   post-yield (x > 1):
//     no drawing:                 g = 0 (brittle: the record ends shortly after the break)
//     drawing:                    g = 1 - q (1 - exp(-(x - 1) / drop_width))  (q: the yield drop, 0 = none)
//   f_cond = (v / v_ref)^m * (1 + c (T - T_ref)) * (XMD ? xmd_ratio : 1) * (1 + replicate scatter)
// Outside the vocabulary (for the "unexplained" test): toe_strain s > 0 adds grip slack, the measured strain
// is e + s with a quadratic take-up F(e') = F'(0) e'^2 / (4 s) for e' < 2 s (matching value and slope).
// Noise: Gaussian, sd noise_fraction x Fy, on every recorded point.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gmdem::testing {

struct SyntheticHdpe {
    double yield_strength_kN_per_m = 22.0;  // at the reference condition (GRI-GM13 1.5 mm minimum)
    double yield_strain = 0.12;
    double pre_yield_exponent = 1.0;  // n; initial tangent n x the secant to yield (docs/hdpe-facts.md)
    bool drawing = false;             // false: brittle at yield; true: draws on after yield
    double yield_drop = 0.0;          // fraction of the yield force lost as the neck forms (HDPE ~0.2-0.4)
    double drop_width = 0.15;         // of the yield strain
    double curve_end_strain = 0.0;    // 0: 1.15 x yield strain when brittle, 3 x when drawing
    double rate_exponent = 0.0;       // m
    double reference_speed_mm_min = 50.0;
    double temperature_coefficient_per_C = 0.0;  // c
    double reference_temperature_C = 23.0;
    double xmd_ratio = 1.0;             // XMD / MD strength and stiffness
    double toe_strain = 0.0;            // grip slack (not in the vocabulary)
    double noise_fraction = 0.01;       // of Fy, per point
    double replicate_cv = 0.02;         // per test, on the force scale
    double replicate_strain_cv = 0.01;  // per test, on the yield strain
    int points = 60;
    unsigned seed = 1;
};

struct SyntheticCondition {
    double speed_mm_min = 50;
    double temperature_C = 23;
    std::string direction = "MD";
    int replicates = 3;
};

namespace detail {

inline double shape(const SyntheticHdpe& h, double x) {
    if (x <= 1.0) return h.pre_yield_exponent == 1.0 ? x : 1.0 - std::pow(1.0 - x, h.pre_yield_exponent);
    if (!h.drawing) return 0.0;
    return 1.0 - h.yield_drop * (1.0 - std::exp(-(x - 1.0) / h.drop_width));
}

}  // namespace detail

// A dataset (schemas/dataset.schema.json) with one tensile test per replicate of each condition.
inline nlohmann::json synthetic_dataset(const SyntheticHdpe& h,
                                        const std::vector<SyntheticCondition>& conditions,
                                        const std::string& name = "synthetic-hdpe") {
    std::mt19937 rng(h.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    nlohmann::json tests = nlohmann::json::array();
    for (const auto& c : conditions) {
        double f = std::pow(c.speed_mm_min / h.reference_speed_mm_min, h.rate_exponent) *
                   (1.0 + h.temperature_coefficient_per_C * (c.temperature_C - h.reference_temperature_C)) *
                   (c.direction == "XMD" ? h.xmd_ratio : 1.0);
        for (int r = 0; r < c.replicates; ++r) {
            const double fy = h.yield_strength_kN_per_m * f * (1.0 + h.replicate_cv * normal(rng));
            const double ey = h.yield_strain * (1.0 + h.replicate_strain_cv * normal(rng));
            const double end =
                h.curve_end_strain > 0 ? h.curve_end_strain : (h.drawing ? 3.0 : 1.15) * h.yield_strain;
            nlohmann::json rows = nlohmann::json::array();
            for (int k = 0; k <= h.points; ++k) {
                const double e_meas = end * k / h.points;
                double force;
                if (h.toe_strain > 0) {
                    const double s = h.toe_strain;
                    const double slope0 = fy * detail::shape(h, 1e-6) / 1e-6 / ey;  // F'(0)
                    force = e_meas < 2 * s ? slope0 * e_meas * e_meas / (4 * s)
                                           : fy * detail::shape(h, (e_meas - s) / ey);
                } else {
                    force = fy * detail::shape(h, e_meas / ey);
                }
                if (k > 0) force += h.noise_fraction * h.yield_strength_kN_per_m * normal(rng);
                rows.push_back({e_meas, force});
            }
            // The measured peak is recorded exactly at the yield point (a tester samples densely there).
            const double e_peak = ey + h.toe_strain;
            rows.push_back({e_peak, fy});
            std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
            nlohmann::json t = {
                {"id", c.direction + "-" + std::to_string(static_cast<int>(c.speed_mm_min)) + "mm-" +
                           std::to_string(static_cast<int>(c.temperature_C)) + "C-" + std::to_string(r + 1)},
                {"kind", "tensile"},
                {"standard", "ASTM-D6693-IV"},
                {"speed_mm_min", c.speed_mm_min},
                {"temperature_C", c.temperature_C},
                {"curve", {{"columns", {"strain", "force_per_width_kN_per_m"}}, {"rows", rows}}}};
            if (!c.direction.empty()) t["direction"] = c.direction;
            tests.push_back(t);
        }
    }
    return {{"name", name},
            {"material",
             {{"polymer", "HDPE"}, {"thickness_mm", 1.5}, {"description", "synthetic (tests/synthetic)"}}},
            {"tests", tests}};
}

}  // namespace gmdem::testing
