#pragma once
// The paper's calibration procedure (section 3) against index-test targets (calibration_targets.hpp):
//   1. alpha = Ks / Kn fixed (stiffness_ratio, 0.3 by default);
//   2. E_i found so the simulated modulus matches the target (root_search: proportional first step, then
//      safeguarded log-log secant / bisection), Cn = Cs held;
//   3. Cn = Cs found so the simulated yield strength matches, E_i held (the last run of step 2 is the
//      start point, so its first step is proportional at no extra run);
//   4. if Cn moved the modulus out of tolerance, steps 2-3 repeat (within the per-parameter run limit);
//   5. a puncture run with the calibrated set when a puncture job is given: a prediction, not fitted.
//
// Spec (schemas/job-calibration.schema.json):
//   {"kind": "calibration", "label"?, "base": TENSILE JOB (its specimen stands for the sheet; its
//    parameters are the start point), "puncture"?: PUNCTURE JOB, "targets": {...},
//    "stiffness_ratio"?: 0.3, "initial"?: {"particle_modulus_Pa", "cohesion_Pa"},
//    "tolerances"?: {"modulus_relative": 0.01, "yield_strength_relative": 0.01},
//    "max_iterations_per_parameter"?: 8, "output_set"?: NAME}
// The paper's Table 3 (E_i = 3e9 Pa, Cn = Cs = 1e9 Pa) is reported as a reference point only.
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/child_runner.hpp"
#include "engine/io/job_runner.hpp"

namespace gmdem::analysis {

// A calibration that did not converge (or could not start): what() is the reason; result is the full
// result document with "status": "failed", "reason", "best" (the best point found) and the provenance.
struct CalibrationFailed : io::JobError {
    CalibrationFailed(const std::string& reason, nlohmann::json result_doc)
        : io::JobError(reason), result(std::move(result_doc)) {}
    nlohmann::json result;
};

struct CalibrationHooks {
    // After each child run: (label, summary, runs so far, the most runs the calibration may make).
    std::function<void(const std::string&, const nlohmann::json&, int, int)> on_child_done;
};

// Runs the calibration. prepare validates and resolves the base/puncture jobs (their "parameters" may name
// a set); run runs each child. Returns the result document (status "converged"):
//   {"status", "parameters": {complete set}, "parameter_set": {name, description, source, parameters},
//    "targets", "specimen_targets", "notes": [...], "searches": [...], "final": {per target: simulated,
//    target, relative_error, fitted}, "puncture": {...} | null, "reference": {...},
//    "provenance": {"targets", "children": [{label, job, summary}], "iterations", "final_errors",
//                   "wall_seconds"}}
// Throws CalibrationFailed (non-convergence, a failed child, a bad spec) and io::JobCancelled.
nlohmann::json run_calibration(const nlohmann::json& spec, const ChildPreparer& prepare,
                               const ChildRunner& run, const CalibrationHooks& hooks = {});

}  // namespace gmdem::analysis
