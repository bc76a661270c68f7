#pragma once
// How one simulated test departs from its measurement (docs/discrepancy.md), and the noise floor the
// replicates give. Every curve error is normalised by the measured peak.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/curve_features.hpp"
#include "engine/analysis/measured_dataset.hpp"
#include "engine/analysis/test_simulation.hpp"

namespace gmdem::analysis {

// Curve regions, in multiples of the measured abscissa at peak.
struct Region {
    const char* name;
    double lo, hi;
};
inline constexpr Region kRegions[] = {
    {"initial", 0.0, 0.4}, {"pre_peak", 0.4, 1.0}, {"post_peak", 1.0, 1e300}};

struct TestComparison {
    std::size_t test = 0;
    bool has_curve = false;
    double nrmse = 0;             // over the measured curve range (curve tests)
    double peak_log_ratio = 0;    // ln(measured peak / simulated peak)
    double x_peak_log_ratio = 0;  // ln(measured / simulated abscissa at peak); 0 when not measured
    // ln(k0/ksec measured) - ln(k0/ksec simulated): > 0 when the measurement is more curved before its peak
    // than the model (k0: initial slope, ksec: secant to the peak).
    double shape_log_ratio = 0;
    double post_peak_excess =
        0;  // measured - simulated mean force after the peak / measured peak (-1 flag: none)
    bool has_post_peak = false;
    double region_residual[3] = {0, 0, 0};  // mean (simulated - measured) / peak per kRegions entry
    double error = 0;  // the test's error: nrmse for curves, |peak_log_ratio| for summaries
    Curve residual;    // (simulated - measured) / peak at the compared points (curve tests)
};

TestComparison compare_test(const MeasuredTest& m, std::size_t index, const SimulatedTest& sim);
nlohmann::json comparison_json(const TestComparison& c, const MeasuredTest& m);

// How far a test's curve departs from the model beyond what its anchors' curves (other tests in the same
// model) depart at the same abscissa: the RMS over its residual's points of its residual less the anchors'
// mean residual there, over the anchors whose compared range spans that point (where none does, the residual
// counts whole). A shape misfit common to the conditions cancels; a condition's change of the curve does not.
// -1 when the test or every anchor lacks a curve.
double curve_change_error(const TestComparison& held, const std::vector<const TestComparison*>& anchors);

// Scatter among replicates (tests of one condition group), pooled over the groups.
struct NoiseFloor {
    int dof = 0;                  // sum over groups of (replicates - 1)
    bool assumed = false;         // no replicates: the values are assumptions (stated in the report)
    double peak_log_sd = 0.05;    // sd of ln(peak)
    double shape_log_sd = 0.10;   // sd of ln(k0 / ksec)
    double post_peak_sd = 0.05;   // sd of the mean post-peak force / peak
    double curve_nrmse = 0.05;    // RMS of a replicate's curve about its group mean, / peak
    bool curve_measured = false;  // curve_nrmse comes from replicated curves (else it is the assumed value)
};

NoiseFloor noise_floor(const MeasuredDataset& d);

// The squared error (TestComparison::error) a test shows against a model without bias, which no extension
// can remove: its scatter about its condition's mean (the replicates' pooled figure, point noise included)
// or, without replicates, the point noise along its curve alone (a summary value then counts as all error).
double error_noise_variance(const MeasuredTest& m, const NoiseFloor& n);
nlohmann::json noise_json(const NoiseFloor& n);

}  // namespace gmdem::analysis
