#pragma once
// The discrepancy analysis (docs/discrepancy.md): given measured index-test data, where does the calibrated
// bonded-sphere model depart from it, which physical effect explains each departure, which bond-law
// extension captures it, and how much does it gain on data it was not fitted to.
//   a) baseline: the paper's calibration (calibration.hpp) on the reference tensile condition's tests
//      (mean peak and strain at peak; no modulus: the secant), or a stored parameter set ("start");
//   b) every test's condition simulated (test_simulation.hpp) and compared (test_comparison.hpp);
//      replicates give the noise floor;
//   c) diagnosis against the conditions and curve regions (discrepancy_diagnosis.hpp);
//   d) each finding's extension (model_extension.hpp) fitted by DEM runs and validated by
//      leave-one-condition-out (extension_fit.hpp); an effect earns its place when the held-out error where
//      it acts falls by at least min_gain (or, where no fold can be held out, the information criterion by
//      10). Curve-shape effects one at a time; condition effects jointly: every subset fitted together,
//      the admissible one with the lowest held-out error selected (model_selection in the report);
//   e) the kept extensions refitted jointly: the selected model, stored as a parameter-set revision;
//   f) what stays structured is reported as unexplained, with where it is.
//
// Spec (schemas/job-discrepancy.schema.json):
//   {"kind": "discrepancy", "label"?, "dataset": {"inline": DATASET, "resolved_from"?} | DATASET,
//    "start"?: "calibrate" (default) | SET NAME, "parameters"?: the calibration's start set (default
//    "meidani2017-hdpe"), "tensile"?: {specimen, loading, numerics} (default: the paper's 1-layer Type IV),
//    "puncture"?: {specimen, loading, probe, numerics} (default: the paper's 1-layer disc),
//    "fit_tensile"? / "fit_puncture"?: reduced specimens for the fits' inner loop,
//    "options"?: {"effects": [...], "t_critical": 4, "false_alarm_rate": 0.01, "min_gain": 0.2,
//                 "curve_points": 40, "max_fit_iterations": 8, "fit_method": "levenberg-marquardt",
//                 "reduced_tolerance": 0.05},
//    "output_set"?: NAME}
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/test_simulation.hpp"

namespace gmdem::analysis {

struct DiscrepancyHooks {
    // After each DEM run that was not a cache hit: (label, runs so far, phase: "calibration", "baseline",
    // "fit <effect>", "held-out <effect>", "selected").
    std::function<void(const std::string& label, int runs, const std::string& phase)> on_run;
};

struct DiscrepancyOutcome {
    nlohmann::json result;    // the report (see discrepancy.cpp's header comment of build_report)
    nlohmann::json overlays;  // {"tests": [{id, kind, x_label, y_label, x, measured, baseline, extended}]}
    nlohmann::json table;     // {"columns", "rows"}: per test, baseline and selected-model errors
};

// Throws io::JobError with the reason (bad spec, a failed calibration or child), io::JobCancelled.
DiscrepancyOutcome run_discrepancy(const nlohmann::json& spec, const ChildPreparer& prepare,
                                   const CurveRunner& run, const DiscrepancyHooks& hooks = {});

// The default tensile / puncture templates (the paper's 1-layer specimens; see schemas/examples).
nlohmann::json default_discrepancy_templates();

// The spec with its "tensile" and "puncture" blocks merged over the default templates (RFC 7386 JSON merge:
// a block gives only what it changes; a specimen of another shape replaces the default specimen) and
// "fit_tensile" / "fit_puncture", where given, merged over those. Idempotent on schema-valid specs (they
// hold no nulls), so a spec completed at submission runs the same.
nlohmann::json discrepancy_spec_with_defaults(const nlohmann::json& spec);

}  // namespace gmdem::analysis
