// analysis::root_search: near-proportional responses converge in a few evaluations; failures say why.
#include "engine/analysis/root_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <boost/math/tools/roots.hpp>

namespace {

using gmdem::analysis::root_search;
using gmdem::analysis::RootSearchOptions;

RootSearchOptions opts(double target, double tol = 0.01, int max_evaluations = 8) {
    RootSearchOptions o;
    o.target = target;
    o.relative_tolerance = tol;
    o.max_evaluations = max_evaluations;
    return o;
}

TEST(RootSearch, ProportionalResponseConvergesInOneStep) {
    int n = 0;
    auto f = [&](double p) {
        ++n;
        return 40.0 * p;
    };
    const auto r = root_search(f, 3.0, 120.0, opts(80.0));
    ASSERT_TRUE(r.converged) << r.reason;
    EXPECT_NEAR(r.best.parameter, 2.0, 2.0 * 1e-12);
    EXPECT_EQ(r.evaluations, 1);
    EXPECT_EQ(n, 1);
    EXPECT_EQ(r.points.front().step, "start");
}

TEST(RootSearch, MildlyNonlinearResponseConvergesInFewRuns) {
    // r = 40 p^0.9 (1 + 0.05 sin p): a power law with a wobble.
    auto f = [](double p) { return 40.0 * std::pow(p, 0.9) * (1 + 0.05 * std::sin(p)); };
    for (double target : {20.0, 60.0, 150.0, 400.0}) {
        const auto r = root_search(f, 3.0, std::nullopt, opts(target, 0.001));
        ASSERT_TRUE(r.converged) << target << ": " << r.reason;
        EXPECT_LE(r.evaluations, 5) << target;
        EXPECT_NEAR(f(r.best.parameter) / target, 1.0, 0.001);
    }
}

TEST(RootSearch, StartWithinToleranceNeedsNoRun) {
    int n = 0;
    auto f = [&](double p) {
        ++n;
        return p;
    };
    const auto r = root_search(f, 1.0, 1.005, opts(1.0));
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.evaluations, 0);
    EXPECT_EQ(n, 0);
}

TEST(RootSearch, StrongNonlinearityIsBracketedAndBisected) {
    // A step response near the root: the secant overshoots, the bracket keeps it safe.
    auto f = [](double p) { return p < 2.0 ? 10.0 * p : 20.0 + 200.0 * (p - 2.0); };
    const auto r = root_search(f, 1.0, std::nullopt, opts(60.0, 0.01, 30));
    ASSERT_TRUE(r.converged) << r.reason;
    EXPECT_NEAR(f(r.best.parameter) / 60.0, 1.0, 0.01);
}

TEST(RootSearch, NonConvergenceReportsBestPointAndReason) {
    auto f = [](double p) { return 10.0 * std::pow(p, 3.0); };  // far from proportional
    RootSearchOptions o = opts(1000.0, 1e-6, 2);
    o.max_exponent = 1.0;  // the secant cannot learn the real exponent
    const auto r = root_search(f, 1.0, std::nullopt, o);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.evaluations, 2);
    EXPECT_NE(r.reason.find("after 2 evaluations"), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find("best"), std::string::npos) << r.reason;
    for (const auto& p : r.points) EXPECT_LE(std::abs(r.best.relative_error), std::abs(p.relative_error));
}

TEST(RootSearch, FlatResponseFails) {
    auto f = [](double) { return 5.0; };
    const auto r = root_search(f, 1.0, std::nullopt, opts(10.0, 0.01, 8));
    EXPECT_FALSE(r.converged);
    EXPECT_FALSE(r.reason.empty());
    EXPECT_NEAR(r.best.response, 5.0, 1e-12);
}

TEST(RootSearch, AFlatStretchIsSteppedAcross) {
    // A brittle run whose bonds never break within its travel reads the same force for any strength above
    // 2.52; below, the peak is proportional to it. Target 4.7 at p = 0.94.
    auto f = [](double p) { return std::min(5.0 * p, 12.6); };
    const auto r = root_search(f, 10.0, std::nullopt, opts(4.7, 0.01, 8));
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_NEAR(r.best.parameter, 0.94, 0.01);
    EXPECT_EQ(r.points[2].step, "proportional (flat)");
}

TEST(RootSearch, FlatEverywhereSaysSo) {
    auto f = [](double) { return 5.0; };
    const auto r = root_search(f, 1.0, std::nullopt, opts(10.0, 0.01, 8));
    EXPECT_NE(r.reason.find("does not change"), std::string::npos) << r.reason;
}

TEST(RootSearch, NonPositiveResponseStopsWithReason) {
    auto f = [](double p) { return p > 2 ? 0.0 : p; };
    const auto r = root_search(f, 1.0, std::nullopt, opts(10.0));
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("not a positive number"), std::string::npos) << r.reason;
}

// A trial too weak to carry load reads no response (a dynamic run whose bonds break at once): the search
// steps back halfway towards its last answered point and goes on, instead of failing.
TEST(RootSearch, ATrialWithNoResponseIsSteppedBackFrom) {
    auto f = [](double p) { return p < 0.6 ? -0.0 : p * p; };
    RootSearchOptions o = opts(1.0);
    o.prior_exponent = 0.5;  // the first step overshoots into the region without a response
    const auto r = root_search(f, 4.0, std::nullopt, o);
    ASSERT_TRUE(r.converged) << r.reason;
    EXPECT_NEAR(r.best.parameter, 1.0, 0.01);
    EXPECT_TRUE(
        std::any_of(r.points.begin(), r.points.end(), [](const auto& p) { return p.step == "retreat"; }));
    for (const auto& p : r.points) EXPECT_GT(p.response, 0.0);  // the unanswered trial is no point
}

TEST(RootSearch, DecreasingResponseIsReported) {
    auto f = [](double p) { return 100.0 / p; };
    const auto r = root_search(f, 1.0, std::nullopt, opts(50.0, 0.001, 8));
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("does not increase"), std::string::npos) << r.reason;
}

// Against Boost.Math's TOMS 748 (bracket_and_solve_root from the same start, its bracket grown by 2, 4 or 10,
// whichever needs fewest runs in all), on the calibration's kind of response: power laws r = p^b (1 + w sin
// 3p) over two decades of target. Each counts its evaluations up to the first within 1 % of the target (TOMS
// 748 has no such stop: its bracket narrows past it). The local power-law step needs fewer where the response
// is near a power law.
TEST(RootSearch, NeedsFewerRunsThanToms748OnPowerLawResponses) {
    struct Found {};  // ends TOMS 748 at its first evaluation within tolerance
    struct Case {
        double b, wobble, target;
    };
    std::vector<Case> cases;
    for (const double b : {0.6, 0.9, 1.0, 1.3, 2.0})
        for (const double wobble : {0.0, 0.03})
            for (const double target : {0.1, 0.5, 2.0, 8.0, 10.0}) cases.push_back({b, wobble, target});
    const auto response = [](const Case& c, double p) {
        return std::pow(p, c.b) * (1 + c.wobble * std::sin(3 * p));
    };
    std::vector<int> ours;
    for (const Case& c : cases) {
        const auto r = root_search([&](double p) { return response(c, p); }, 1.0, std::nullopt,
                                   opts(c.target, 0.01, 30));
        ASSERT_TRUE(r.converged) << c.b << " " << c.target << ": " << r.reason;
        ours.push_back(r.evaluations);
    }
    const auto total = [](const std::vector<int>& v) { return std::accumulate(v.begin(), v.end(), 0); };
    const auto median = [](std::vector<int> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    std::vector<int> toms;
    double toms_factor = 0;
    for (const double factor : {2.0, 4.0, 10.0}) {
        std::vector<int> runs;
        for (const Case& c : cases) {
            int n = 0;
            const auto g = [&](double p) {
                ++n;
                const double v = response(c, p) / c.target - 1;
                if (std::abs(v) <= 0.01) throw Found{};
                return v;
            };
            std::uintmax_t iterations = 100;
            try {
                boost::math::tools::bracket_and_solve_root(
                    g, 1.0, factor, true, boost::math::tools::eps_tolerance<double>(40), iterations);
            } catch (const Found&) {
            }
            runs.push_back(n);
        }
        if (toms.empty() || total(runs) < total(toms)) toms = runs, toms_factor = factor;
    }
    EXPECT_LT(median(ours), median(toms)) << "root_search " << median(ours) << ", TOMS 748 " << median(toms);
    EXPECT_LT(total(ours), total(toms)) << "root_search " << total(ours) << ", TOMS 748 " << total(toms);
    std::printf(
        "evaluations to 1 %% over %zu searches: root_search median %d, total %d; TOMS 748 (bracket x %g) "
        "median %d, total %d\n",
        cases.size(), median(ours), total(ours), toms_factor, median(toms), total(toms));
}

TEST(RootSearch, EvaluationErrorsPropagate) {
    auto f = [](double p) -> double {
        if (p > 1.5) throw std::runtime_error("child failed");
        return p;
    };
    EXPECT_THROW(root_search(f, 1.0, std::nullopt, opts(10.0)), std::runtime_error);
}

}  // namespace
