#pragma once
// The discrepancy analysis's keep rule (docs/discrepancy.md, "The gain measure"): an extension stays where
// its held-out error falls by at least min_gain over the folds where its effect acts and rises by less than
// that elsewhere; with no fold to hold out, where the information criterion falls by more than 10.
#include <string>

#include "engine/analysis/extension_fit.hpp"

namespace gmdem::analysis {

// options.condition_gain_measure: what a condition effect's gain is judged on (HeldOutFold).
enum class ConditionGainMeasure { PeakChange, CurveChange, Curve };

struct KeepRule {
    double min_gain = 0.2;     // options.min_gain: the least reduction kept, the most rise allowed
    bool beyond_noise = true;  // options.gain_measure "beyond_noise": judge the part of the error above it
    ConditionGainMeasure condition_measure = ConditionGainMeasure::PeakChange;
};

struct KeepDecision {
    bool keep = false;
    std::string why;  // the report's sentence: the errors, the verdict and what it needed
};

// With the sentence that says why. condition: a condition effect, whose gain is judged on a change error
// (HeldOutFold in engine/analysis/extension_fit.hpp), where a curve-shape misfit common to every condition
// cancels: rule.condition_measure's, and its curve error where it acts may then rise by less than min_gain.
KeepDecision keep_decision(const KeepRule& rule, const HeldOut& ho, double aic_change, bool condition);

}  // namespace gmdem::analysis
