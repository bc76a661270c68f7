// The curve change error (engine/analysis/test_comparison.hpp), which judges a condition effect on how a
// held-out curve departs from the model beyond what the reference condition's curves depart: a shape misfit
// that scales with the condition cancels to round-off, a missed change of scale comes back as its analytic
// size, and where no anchor's record reaches the residual counts whole.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "engine/analysis/test_comparison.hpp"

using namespace gmdem::analysis;

namespace {

constexpr int kPoints = 81;

// A saturating measured shape and the bilinear model shape that misses its knee (peaks 1 and 1).
double measured_shape(double x) {
    return 1.0 - std::exp(-x / 0.08);
}
double model_shape(double x) {
    return std::min(x / 0.15, 1.0);
}

Curve sampled(const std::function<double(double)>& f, double scale, double x_end) {
    Curve c;
    for (int i = 0; i < kPoints; ++i) {
        const double x = x_end * i / (kPoints - 1);
        c.x.push_back(x);
        c.y.push_back(scale * f(x));
    }
    return c;
}

TestComparison compared(double measured_scale, double model_scale, double x_end = 0.5) {
    MeasuredTest m;
    m.kind = "tensile";
    m.curve = sampled(measured_shape, measured_scale, x_end);
    m.peak = *std::max_element(m.curve->y.begin(), m.curve->y.end());
    SimulatedTest sim;
    sim.curve = sampled(model_shape, model_scale, 0.6);
    return compare_test(m, 0, sim);
}

}  // namespace

TEST(CurveChangeError, AShapeMisfitThatScalesWithTheConditionCancels) {
    const TestComparison anchor = compared(1.0, 1.0), held = compared(1.15, 1.15);
    ASSERT_GT(held.nrmse, 0.05);  // the shape misfit itself is large
    EXPECT_LT(curve_change_error(held, {&anchor}), 1e-12);
}

TEST(CurveChangeError, AMissedChangeOfScaleComesBackAsItsAnalyticSize) {
    // Held residual (h - 1.15 g) / (1.15 G), anchor's (h - g) / G at the same x: their difference is
    // h(x) (1 / 1.15 - 1) / G, G the measured peak of the unit curve.
    const TestComparison anchor = compared(1.0, 1.0), held = compared(1.15, 1.0);
    const double g_peak = measured_shape(0.5);
    double ss = 0;
    for (int i = 0; i < kPoints; ++i) {
        const double d = model_shape(0.5 * i / (kPoints - 1)) * (1.0 / 1.15 - 1.0) / g_peak;
        ss += d * d;
    }
    EXPECT_NEAR(curve_change_error(held, {&anchor}), std::sqrt(ss / kPoints), 1e-12);
}

TEST(CurveChangeError, WhereNoAnchorReachesTheResidualCountsWhole) {
    // The anchor's record stops at 0.25: from there on the held curve's own residual is the change error.
    const TestComparison anchor = compared(1.0, 1.0, 0.25), held = compared(1.0, 1.0, 0.5);
    double ss = 0;
    for (std::size_t i = 0; i < held.residual.size(); ++i)
        if (held.residual.x[i] > 0.25) ss += held.residual.y[i] * held.residual.y[i];
    const double anchor_peak = measured_shape(0.25), held_peak = measured_shape(0.5);
    // Below 0.25 the two residuals differ only by their normalising peaks.
    for (std::size_t i = 0; i < held.residual.size(); ++i) {
        const double x = held.residual.x[i];
        if (x > 0.25) continue;
        const double r = model_shape(x) - measured_shape(x);
        const double d = r / held_peak - r / anchor_peak;
        ss += d * d;
    }
    EXPECT_NEAR(curve_change_error(held, {&anchor}), std::sqrt(ss / kPoints), 1e-9);
}

TEST(CurveChangeError, IsNotMeasuredWithoutACurveOnEitherSide) {
    const TestComparison with_curve = compared(1.0, 1.0);
    TestComparison summary;  // a summary-only test: no residual
    EXPECT_EQ(curve_change_error(summary, {&with_curve}), -1.0);
    EXPECT_EQ(curve_change_error(with_curve, {&summary}), -1.0);
    EXPECT_EQ(curve_change_error(with_curve, {}), -1.0);
}
