#pragma once
// Fits an extension's few parameters by DEM runs and measures what it gains on data it was not fitted to.
//
// Objective: the sum over the fit tests of each test's mean squared error (model - measured) / measured peak
// over its measured curve (or, for a summary-only test, the relative peak error), so every test weighs the
// same. An overall force scale (level: E_i, Cn and Cs together) is re-fitted in closed form at every trial
// (variable projection), because a changed bond law moves the calibrated peak.
// Search, in the parameters scaled to their bounds, from the best of the extension's fixed starts (or the
// given start): BOBYQA (NLopt's LN_BOBYQA, derivative-free, bounded; a quadratic model through the evaluated
// points, so the noise of a stepwise DEM objective does not enter a finite difference) with a budget of
// max_iterations x (parameters + 2) evaluations, or Levenberg-Marquardt on a forward-difference Jacobian
// (each column one DEM run per distinct simulated condition) for at most max_iterations steps. Without a
// given start, a search that leaves a parameter at its start is followed by a global stage: Sobol points
// over the bounds (FitSetup::global_points_per_parameter per parameter), a second search from the best (and,
// where Levenberg-Marquardt stalls there too, BOBYQA with a trust region as wide as the points' spacing), the
// lower result kept.
// Either way the standard errors come from a forward-difference Jacobian at the fit. Held-out gain:
// leave-one-condition-out over every condition but the reference one (where the baseline was calibrated, so
// it is never a fair hold-out): refit without the condition, predict it, and compare with the baseline's
// error there. Folds in which the effect cannot be identified from the remaining tests (one speed left for a
// rate law, one direction for anisotropy) are skipped and counted.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/measured_dataset.hpp"
#include "engine/analysis/model_extension.hpp"
#include "engine/analysis/test_comparison.hpp"
#include "engine/analysis/test_simulation.hpp"

namespace gmdem::analysis {

// Levenberg-Marquardt is the default: over the Eyring family (docs/discrepancy.md, "Fit method") BOBYQA took
// more runs and its selected models fitted no better.
enum class FitMethod { LevenbergMarquardt, Bobyqa };

struct FitSetup {
    const MeasuredDataset* data = nullptr;
    TestSimulator* simulator = nullptr;
    nlohmann::json baseline;              // the calibrated baseline parameters (complete set)
    std::vector<AppliedExtension> fixed;  // other extensions, held at their values
    ExtensionContext context;
    std::size_t curve_points = 40;  // measured points per curve the objective uses
    int max_iterations = 8;
    FitMethod method = FitMethod::LevenbergMarquardt;
    // A fit without a given start whose local search leaves a parameter at its start evaluates this many
    // points per parameter of a Sobol sequence over the bounds (a global stage, its runs at once), searches
    // again from the best and keeps the lower result; 0: the fixed starts only.
    int global_points_per_parameter = 4;
    // Per test of the dataset: the squared error no model removes (error_noise_variance); empty: none known.
    std::vector<double> noise_variance;
    // The variance of a test's ln(peak) about its condition's mean (the replicates'; 0 without replicates,
    // where all of a peak error counts as error, as for a summary value).
    double peak_noise_variance = 0;
};

struct FitResult {
    AppliedExtension extension;             // all values (a joint extension's concatenated)
    std::vector<AppliedExtension> applied;  // the same, one per part (split_values)
    std::vector<double> sigma;              // one standard error per parameter (linearised, residual-scaled)
    double level = 1;
    double objective = 0;  // the objective at the fit
    double baseline_objective = 0;
    int evaluations = 0;
    bool converged = false;
    std::string start;  // where the local search began: "initial", "alternative K" or "global K" (1-based)
    double aic_change = 0;  // n ln(SSE / SSE_baseline) + 2 k, k = parameters + level
    std::vector<std::string> notes;
};

FitResult fit_extension(const FitSetup& s, const Extension& x, const std::vector<std::size_t>& fit_tests,
                        const std::vector<double>* start = nullptr);

// The model: baseline + fixed + the fit's extension, at the fit's level.
nlohmann::json fitted_parameters(const FitSetup& s, const FitResult& r);

// Simulates the tests' conditions with a parameter set and compares each test.
std::vector<TestComparison> evaluate_model(const MeasuredDataset& d, TestSimulator& sim,
                                           const nlohmann::json& params,
                                           const std::vector<std::size_t>& tests, const std::string& label);

// Held-out folds are relevant to an effect when their tests differ from the reference condition in what the
// effect acts on (speed, temperature, direction; every fold for a curve-shape effect). The gain is measured
// on those; the others only show that the extension does no harm where it should change nothing.
// A condition effect predicts how the test changes from the reference condition; a shape misfit common to
// every condition shifts each test alike and cancels in that change. So each held-out test of a condition
// effect's fold also carries two change errors against its anchor tests (the reference condition's, or for
// another test kind its largest condition's) in the same model: the peak change error, ln(measured / model
// peak) less the anchors' mean of that, and the curve change error (curve_change_error in
// engine/analysis/test_comparison.hpp).
struct ChangeSums {
    std::size_t tests = 0;                 // tests with this change error (0: not measured)
    double sse_before = 0, sse_after = 0;  // sums of its squares: the given model, refitted without the fold
    double noise_ss = 0;                   // their noise: the test's noise variance x (1 + 1 / anchor tests)
};

struct HeldOutFold {
    std::string label;
    std::size_t group = 0;  // the condition group its tests come from
    std::size_t tests = 0;
    double sse_before = 0, sse_after = 0;  // sums of squared test errors: the given model, refitted without
    double noise_ss = 0;                   // the sum of its tests' noise variances (FitSetup::noise_variance)
    ChangeSums peak_change;                // the noise from FitSetup::peak_noise_variance
    ChangeSums curve_change;               // the noise from FitSetup::noise_variance
};

// The RMS of a change error over folds, whole and beyond its noise; 0 tests: not measured (a curve-shape
// effect's folds, or no anchor).
struct ChangeError {
    std::size_t tests = 0;
    double before = 0, after = 0, before_beyond_noise = 0, after_beyond_noise = 0, noise = 0;
};

struct HeldOut {
    int folds = 0, skipped = 0;    // relevant folds
    double before = 0, after = 0;  // RMS of the relevant held-out tests' errors: baseline, extended
    // The part of those errors a model can remove, sqrt(max(0, MSE - mean noise variance)), and the RMS
    // noise.
    double before_beyond_noise = 0, after_beyond_noise = 0, noise = 0;
    int other_folds = 0;
    double other_before = 0, other_after = 0;  // the same over the other folds
    ChangeError peak_change, curve_change;     // over the relevant folds (HeldOutFold)
    nlohmann::json detail =
        nlohmann::json::array();  // per fold: {held_out, tests, before, after, values, level}
    std::vector<HeldOutFold> fold_list;
};

// `baseline_cmp`: the baseline's comparison for every test of the dataset (indexed by test). The folds are
// conditions, or a condition's replicates where holding the whole condition out would leave an effect of
// `design` (default: x's own) unidentifiable; the same design gives every candidate model the same folds.
HeldOut leave_one_condition_out(const FitSetup& s, const Extension& x, const FitResult& full,
                                const std::vector<TestComparison>& baseline_cmp,
                                const std::vector<Effect>& design = {});

// The tests a held-out test of `kind` measures its peak change from (HeldOutFold): the reference condition's
// when it is of that kind, else the largest other condition of that kind but `held_group`; empty: none.
std::vector<std::size_t> peak_anchor_tests(const MeasuredDataset& d, const std::string& kind,
                                           std::size_t held_group);

// The RMS test error over the folds whose condition `where` accepts: the given model's (before) or the
// refitted one's (after); 0 when there is none. `count`: how many folds that is.
double heldout_rms(const MeasuredDataset& d, const std::vector<HeldOutFold>& folds,
                   const std::function<bool(const ConditionGroup&)>& where, bool after, int* count = nullptr);

// Sets h's figures (errors, beyond the noise, the noise, fold counts, the peak change errors) where the
// effect `acts` and elsewhere:
// `before` from before_folds (their refitted errors when before_refitted, else the given model's), `after`
// from after_folds' refitted errors. The folds lists share one design.
void summarise_heldout(HeldOut& h, const MeasuredDataset& d, const std::vector<HeldOutFold>& before_folds,
                       bool before_refitted, const std::vector<HeldOutFold>& after_folds,
                       const std::function<bool(const ConditionGroup&)>& acts);

// True when a condition differs from the reference in what the effect acts on (every condition for a
// curve-shape effect).
bool acts_on(Effect e, const ConditionGroup& g, const ConditionGroup& ref);

// True when the tests let the extension's parameter be identified (distinct speeds, temperatures, both
// directions, curves past the peak...).
bool identifiable(const MeasuredDataset& d, Effect e, const std::vector<std::size_t>& tests);

}  // namespace gmdem::analysis
