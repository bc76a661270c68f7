// engine/core/power_function.hpp: x^y = exp(y ln x) in basic operations (the elastoplastic law's pre-yield
// curve, which the AVX-512 kernel repeats bit for bit), against the C library's correctly rounded-or-nearly
// std::pow, std::log and std::exp as the independent expectation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "engine/core/power_function.hpp"

using namespace gmdem;

namespace {

double relative_error(double got, double want) {
    return std::abs(got - want) / std::abs(want);
}

}  // namespace

TEST(PowerFunction, LogIsWithinAFewUlpOverTheWholeRange) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> exponent(-1070.0, 1020.0);
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
        const double x = std::exp2(exponent(rng));
        if (std::abs(x - 1.0) < 1e-3) continue;  // near 1 ln x -> 0: relative error is not the measure there
        worst = std::max(worst, relative_error(log_of_positive(x), std::log(x)));
    }
    EXPECT_LT(worst, 4 * std::numeric_limits<double>::epsilon());
    EXPECT_EQ(log_of_positive(1.0), 0.0);
    EXPECT_EQ(log_of_positive(2.0), std::log(2.0));
}

TEST(PowerFunction, ExpIsWithinAFewUlpDownToTheSubnormals) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> y(-708.0, 0.0);  // normal results
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
        const double v = y(rng);
        worst = std::max(worst, relative_error(exp_of(v), std::exp(v)));
    }
    EXPECT_LT(worst, 4 * std::numeric_limits<double>::epsilon());
    EXPECT_EQ(exp_of(0.0), 1.0);
    EXPECT_EQ(exp_of(-800.0), 0.0);                             // below the smallest subnormal
    EXPECT_NEAR(exp_of(-740.0) / std::exp(-740.0), 1.0, 1e-3);  // subnormal: few significant bits left
}

// The law's range: bases in (0, 1], exponents 1 to 10 (Jeon & Yoo's n). exp(y ln x) magnifies the error of
// ln x by |y ln x|, so the bound grows with it.
TEST(PowerFunction, PowerMatchesStdPowOnTheLawsRange) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> base(0.0, 1.0), n(1.0, 10.0);
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
        const double x = base(rng), y = n(rng);
        const double want = std::pow(x, y);
        if (!(want > std::numeric_limits<double>::min())) continue;
        const double scale = 1.0 + std::abs(y * std::log(x));
        worst = std::max(worst, relative_error(power_of_positive(x, y), want) / scale);
    }
    EXPECT_LT(worst, 4 * std::numeric_limits<double>::epsilon());
    EXPECT_EQ(power_of_positive(1.0, 3.15), 1.0);
    EXPECT_EQ(power_of_positive(0.0, 2.0), 0.0);
    EXPECT_EQ(power_of_positive(-0.5, 2.0), 0.0);
    EXPECT_NEAR(power_of_positive(0.5, 3.0), 0.125, 1e-16);
}
