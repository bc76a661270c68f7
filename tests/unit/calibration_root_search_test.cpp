// analysis::root_search: near-proportional responses converge in a few evaluations; failures say why.
#include "engine/analysis/root_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

TEST(RootSearch, EvaluationErrorsPropagate) {
    auto f = [](double p) -> double {
        if (p > 1.5) throw std::runtime_error("child failed");
        return p;
    };
    EXPECT_THROW(root_search(f, 1.0, std::nullopt, opts(10.0)), std::runtime_error);
}

}  // namespace
