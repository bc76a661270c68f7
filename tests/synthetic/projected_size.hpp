#pragma once
// The size a kept condition effect should recover from a generator family's dataset: the noise-free peak
// factors of its conditions (tests/synthetic/hdpe_families.hpp) projected onto the extension's form, each
// with a free level, least squares on ln(peak): m of (v / v_ref)^m, c of 1 + c (T - T_ref), a of
// XMD/MD = (1 - a) / (1 + a) (docs/discrepancy.md, "Sizes against their intervals").
#include <cmath>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

#include "tests/synthetic/hdpe_families.hpp"

namespace gmdem::testing::families {

// Least-squares slope of y = a + b x.
inline double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y) {
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < x.size(); ++i) mx += x[i] / x.size(), my += y[i] / y.size();
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
        sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
    return sxy / sxx;
}

// `effect`: rate_dependence, temperature_dependence or anisotropy; `factor`: a condition's noise-free peak
// over the reference condition's.
inline double projected_size(const std::string& effect, const std::function<double(const Condition&)>& factor,
                             const std::vector<Condition>& cs) {
    std::vector<double> x, y;
    if (effect == "rate_dependence") {
        for (const Condition& c : cs)
            if (c.direction == "MD" && c.temperature_C == kRefTemperature)
                x.push_back(std::log(c.speed_mm_min / kRefSpeed)), y.push_back(std::log(factor(c)));
        return least_squares_slope(x, y);
    }
    if (effect == "temperature_dependence") {
        for (const Condition& c : cs)
            if (c.direction == "MD" && c.speed_mm_min == kRefSpeed)
                x.push_back(c.temperature_C - kRefTemperature), y.push_back(std::log(factor(c)));
        const auto misfit = [&](double coef) {  // the level's optimum is the mean residual
            std::vector<double> r;
            for (std::size_t i = 0; i < x.size(); ++i) r.push_back(y[i] - std::log(1 + coef * x[i]));
            const double mean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(r.size());
            double ss = 0;
            for (double v : r) ss += (v - mean) * (v - mean);
            return ss;
        };
        double lo = -0.02, hi = 0.02;  // golden section: 1 + c dT > 0 over 0-60 C
        for (int i = 0; i < 100; ++i) {
            const double x1 = hi - 0.618 * (hi - lo), x2 = lo + 0.618 * (hi - lo);
            if (misfit(x1) < misfit(x2))
                hi = x2;
            else
                lo = x1;
        }
        return 0.5 * (lo + hi);
    }
    const double ratio =
        factor({kRefSpeed, kRefTemperature, "XMD"}) / factor({kRefSpeed, kRefTemperature, "MD"});
    return (1 - ratio) / (1 + ratio);
}

}  // namespace gmdem::testing::families
