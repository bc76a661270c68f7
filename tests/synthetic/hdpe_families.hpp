#pragma once
// Three HDPE tensile laws for measuring the discrepancy diagnosis's detection power and false alarms
// (docs/discrepancy.md, "Detection power"). Written apart from the bond laws (docs/model.md) and from
// synthetic_hdpe.hpp: none uses gmdem's effect forms (power-law rate, linear temperature, 1 + a cos 2 theta,
// the Jeon & Yoo branch). Each sets its effects by their size at the reference condition (50 mm/min, 23 C,
// MD): the peak's change per decade of speed, per C, and XMD against MD.
//   EyringNecking: yield stress of an Eyring process, 1 + beta (asinh(v / v0) - asinh(v_ref / v0)) with
//     v0 = 0.5 mm/min (viscous below it, so the change per decade is not constant); thermal softening
//     exp(k (T - T_ref)); a saturating pre-yield branch (1 - exp(-x / x0)), a yield drop as the neck forms,
//     drawing with G'Sell-Jonas hardening exp(h (e - e_d)^2); breaks at a random elongation.
//   CowperSymondsVoce: 1 + (v / D)^(1/p) with p = 5 (saturates at slow speeds), Arrhenius temperature
//     exp(q (1/T - 1/T_ref)); Voce saturation with linear hardening, no load drop, unbroken at 40 %.
//   JohnsonCookRambergOsgood: (1 + C ln(v / v_ref)) (1 - T*^m), T* = (T - T_r) / (T_m - T_r) with T_r = -50
//   C,
//     T_m = 135 C; Ramberg-Osgood pre-yield e = s / E + alpha (s / s_y)^n, brittle just past the peak.
// XMD multiplies the force by (1 + xmd) in each family: a whole curve scaled, as the anisotropy extension's
// specimen form scales it (two directions leave a contrast no form to differ in; XMD curves of another shape
// are not generated). Replicates scatter in force and strain; every recorded point carries Gaussian noise; a
// design can drop points, start the record late, or keep summaries only.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gmdem::testing::families {

enum class Family { EyringNecking, CowperSymondsVoce, JohnsonCookRambergOsgood };

inline const char* family_name(Family f) {
    switch (f) {
        case Family::EyringNecking:
            return "Eyring, neck and drawing";
        case Family::CowperSymondsVoce:
            return "Cowper-Symonds, Voce, unbroken";
        case Family::JohnsonCookRambergOsgood:
            return "Johnson-Cook, Ramberg-Osgood, brittle";
    }
    return "?";
}

// The hidden effects, as the change of the peak at the reference condition.
struct Effects {
    double rate_per_decade = 0;    // d ln(peak) / d log10(speed), e.g. 0.03
    double temperature_per_C = 0;  // d ln(peak) / dT, e.g. -0.008
    double xmd = 0;                // XMD / MD - 1, e.g. -0.10
};

struct Condition {
    double speed_mm_min = 50;
    double temperature_C = 23;
    std::string direction = "MD";
};

struct Design {
    std::vector<Condition> conditions;
    int replicates = 3;
    double replicate_cv = 0.03;    // per test, on the force
    double strain_cv = 0.02;       // per test, on the strains
    double point_noise = 0.006;    // sd of each point, / the reference peak
    int points = 80;               // recorded points per curve (before any are dropped)
    double missing_fraction = 0;   // points dropped at random
    double late_start_strain = 0;  // the record starts at this strain
    bool summary_only = false;     // yield strength and elongation only, no curves
};

// A lab's programme: a rate series at 23 C MD, a temperature series at 50 mm/min MD, XMD at the reference.
inline std::vector<Condition> lab_programme(std::vector<double> speeds = {5, 50, 500},
                                            std::vector<double> temperatures = {0, 23, 40, 60}) {
    std::vector<Condition> c;
    for (double v : speeds) c.push_back({v, 23, "MD"});
    for (double T : temperatures)
        if (T != 23) c.push_back({50, T, "MD"});
    c.push_back({50, 23, "XMD"});
    return c;
}

constexpr double kRefSpeed = 50, kRefTemperature = 23, kRefYield_kN_m = 22, kRefYieldStrain = 0.12;

namespace detail {

// Johnson-Cook's temperature exponent m that gives d ln f / dT = c at the reference (c < 0), by bisection.
inline double jc_exponent(double c) {
    const double ts = (kRefTemperature + 50.0) / 185.0, span = 185.0;
    auto slope = [&](double m) { return -m * std::pow(ts, m - 1) / span / (1 - std::pow(ts, m)); };
    double lo = 0.05, hi = 200;  // slope(m) rises from -large to 0 as m grows
    for (int i = 0; i < 200; ++i) {
        const double mid = std::sqrt(lo * hi);
        (slope(mid) < c ? lo : hi) = mid;
    }
    return std::sqrt(lo * hi);
}

}  // namespace detail

// The peak's factor at a condition, relative to the reference (exact: no noise).
inline double condition_factor(Family f, const Effects& e, const Condition& c) {
    double rate = 1, temp = 1;
    const double v = c.speed_mm_min, dT = c.temperature_C - kRefTemperature;
    switch (f) {
        case Family::EyringNecking: {
            const double v0 = 0.5, x = kRefSpeed / v0;
            const double beta = e.rate_per_decade / (std::log(10.0) * x / std::sqrt(1 + x * x));
            rate = 1 + beta * (std::asinh(v / v0) - std::asinh(x));
            temp = std::exp(e.temperature_per_C * dT);
            break;
        }
        case Family::CowperSymondsVoce: {
            const double p = 5, share = e.rate_per_decade * p / std::log(10.0);  // u / (1 + u) at v_ref
            const double u = share / (1 - share);
            const double u_at = u * std::pow(v / kRefSpeed, 1 / p);
            rate = (1 + u_at) / (1 + u);
            const double tk = c.temperature_C + 273.15, tref = kRefTemperature + 273.15;
            temp = std::exp(-e.temperature_per_C * tref * tref * (1 / tk - 1 / tref));
            break;
        }
        case Family::JohnsonCookRambergOsgood: {
            rate = 1 + e.rate_per_decade / std::log(10.0) * std::log(v / kRefSpeed);
            if (e.temperature_per_C < 0) {
                const double m = detail::jc_exponent(e.temperature_per_C);
                const double ts = (c.temperature_C + 50) / 185.0, tr = (kRefTemperature + 50) / 185.0;
                temp = (1 - std::pow(ts, m)) / (1 - std::pow(tr, m));
            } else {
                temp = std::exp(e.temperature_per_C * dT);  // a rise with temperature: not JC's form
            }
            break;
        }
    }
    return rate * temp * (c.direction == "XMD" ? 1 + e.xmd : 1.0);
}

// One test's curve: strain -> force per width [kN/m], peak fy at strain ey (the family's shape parameters
// drawn from rng per dataset in `Shape`).
struct Shape {
    double x0 = 0.4;             // Eyring: pre-yield saturation, in yield strains
    double drop = 0.2;           // Eyring: the neck's load drop, fraction of the peak
    double hardening = 3;        // Eyring: G'Sell-Jonas h
    double break_strain = 0.4;   // Eyring: elongation at break
    double voce_strain = 0.03;   // Voce: saturation strain
    double voce_slope = 0.4;     // Voce: linear hardening, peak per unit strain
    double elastic_share = 0.6;  // Ramberg-Osgood: elastic part of the yield strain
    double ro_exponent = 8;      // Ramberg-Osgood n
};

inline Shape draw_shape(Family f, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(0, 1);
    Shape s;
    s.x0 = 0.3 + 0.3 * u(rng);
    s.drop = 0.1 + 0.2 * u(rng);
    s.hardening = 2 + 2 * u(rng);
    s.break_strain = f == Family::EyringNecking ? 0.3 + 0.1 * u(rng) : 0.4;
    s.voce_strain = 0.02 + 0.02 * u(rng);
    s.voce_slope = 0.2 + 0.4 * u(rng);
    s.elastic_share = 0.5 + 0.3 * u(rng);
    s.ro_exponent = 5 + 7 * u(rng);
    return s;
}

// Force per width at strain e for a test of peak fy at ey; the curve's last strain in `end`.
inline double force(Family f, const Shape& s, double fy, double ey, double e) {
    switch (f) {
        case Family::EyringNecking: {
            const double x = e / ey;
            if (x <= 1) return fy * (1 - std::exp(-x / s.x0)) / (1 - std::exp(-1 / s.x0));
            const double neck = 1 - s.drop * (1 - std::exp(-(x - 1) / 0.3));
            const double ed = 2.5 * ey;  // drawing hardens from here
            return fy * neck * (e > ed ? std::exp(s.hardening * (e - ed) * (e - ed)) : 1.0);
        }
        case Family::CowperSymondsVoce: {
            // Scaled so that the force at 40 % (the record's end, its peak) is fy.
            auto g = [&](double x) { return 1 - std::exp(-x / s.voce_strain) + s.voce_slope * x; };
            return fy * g(e * kRefYieldStrain / ey) / g(0.4 * kRefYieldStrain / ey);
        }
        case Family::JohnsonCookRambergOsgood: {
            if (e > ey) return 0.02 * fy;  // broken: the clamps' residual reading
            // e = s/E + alpha (s/fy)^n with the elastic part elastic_share * ey at s = fy: invert by
            // bisection.
            const double el = s.elastic_share * ey, pl = (1 - s.elastic_share) * ey;
            double lo = 0, hi = fy;
            for (int i = 0; i < 80; ++i) {
                const double mid = 0.5 * (lo + hi);
                const double em = el * mid / fy + pl * std::pow(mid / fy, s.ro_exponent);
                (em < e ? lo : hi) = mid;
            }
            return 0.5 * (lo + hi);
        }
    }
    return 0;
}

// Strain at the peak and the record's end for a test whose yield strain is ey.
inline double peak_strain(Family f, double ey) {
    return f == Family::CowperSymondsVoce ? 0.4 * ey / kRefYieldStrain : ey;
}
inline double end_strain(Family f, const Shape& s, double ey) {
    switch (f) {
        case Family::EyringNecking:
            return s.break_strain;
        case Family::CowperSymondsVoce:
            return 0.4 * ey / kRefYieldStrain;
        case Family::JohnsonCookRambergOsgood:
            return 1.1 * ey;
    }
    return ey;
}

// A dataset (schemas/dataset.schema.json), with the noise-free peak of each test beside it.
struct Generated {
    nlohmann::json dataset;
    std::vector<double> true_peak_kN_m;  // per test, in the dataset's order, without replicate scatter
};

inline Generated generate(Family f, const Effects& e, const Design& d, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal(0, 1);
    std::uniform_real_distribution<double> uniform(0, 1);
    const Shape shape = draw_shape(f, rng);
    Generated g;
    nlohmann::json tests = nlohmann::json::array();
    for (const Condition& c : d.conditions) {
        const double fy0 = kRefYield_kN_m * condition_factor(f, e, c);
        for (int r = 0; r < d.replicates; ++r) {
            const double fy = fy0 * (1 + d.replicate_cv * normal(rng));
            const double ey = kRefYieldStrain * (1 + d.strain_cv * normal(rng));
            nlohmann::json t = {{"id", c.direction + "-" + std::to_string(c.speed_mm_min) + "-" +
                                           std::to_string(c.temperature_C) + "-" + std::to_string(r + 1)},
                                {"kind", "tensile"},
                                {"standard", "ASTM-D6693-IV"},
                                {"speed_mm_min", c.speed_mm_min},
                                {"temperature_C", c.temperature_C},
                                {"direction", c.direction}};
            const double e_peak = peak_strain(f, ey);
            if (d.summary_only) {
                t["summary"] = {{"yield_strength_kN_per_m", fy}, {"elongation_at_yield", e_peak}};
            } else {
                nlohmann::json rows = nlohmann::json::array();
                const double end = end_strain(f, shape, ey);
                for (int k = 0; k <= d.points; ++k) {
                    const double x = end * k / d.points;
                    if (x < d.late_start_strain) continue;
                    if (k > 0 && uniform(rng) < d.missing_fraction) continue;
                    double y = force(f, shape, fy, ey, x);
                    if (k > 0) y += d.point_noise * kRefYield_kN_m * normal(rng);
                    rows.push_back({x, y});
                }
                // A tester samples densely at the peak: its reading is in the record.
                rows.push_back({e_peak, force(f, shape, fy, ey, e_peak)});
                std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
                t["curve"] = {{"columns", {"strain", "force_per_width_kN_per_m"}}, {"rows", rows}};
            }
            tests.push_back(t);
            g.true_peak_kN_m.push_back(fy0);
        }
    }
    g.dataset = {
        {"name", "family-dataset"},
        {"material", {{"polymer", "HDPE"}, {"thickness_mm", 1.5}, {"description", "tests/synthetic"}}},
        {"tests", tests}};
    return g;
}

}  // namespace gmdem::testing::families
