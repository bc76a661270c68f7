#include "engine/analysis/keep_rule.hpp"

#include "engine/analysis/number_text.hpp"

namespace gmdem::analysis {

KeepDecision keep_decision(const KeepRule& rule, const HeldOut& ho, double aic_change, bool condition) {
    KeepDecision d;
    if (ho.folds == 0) {
        d.keep = aic_change <= -10.0;
        d.why = "no condition can be held out without losing the effect; information criterion change " +
                num(aic_change) + ": " + (d.keep ? "kept (< -10)" : "dropped (needs < -10)") +
                "; not validated on held-out data";
        return d;
    }
    const ChangeError* change = nullptr;
    if (condition && rule.condition_measure == ConditionGainMeasure::PeakChange) change = &ho.peak_change;
    if (condition && rule.condition_measure == ConditionGainMeasure::CurveChange) change = &ho.curve_change;
    if (change && change->tests == 0) change = nullptr;
    // The gain where the effect acts (of the whole error, or of the part beyond the noise, which is all a
    // model can remove), and no harm of the same size where it should not.
    const double whole_before = change ? change->before : ho.before;
    const double whole_after = change ? change->after : ho.after;
    const double before =
        rule.beyond_noise ? (change ? change->before_beyond_noise : ho.before_beyond_noise) : whole_before;
    const double after =
        rule.beyond_noise ? (change ? change->after_beyond_noise : ho.after_beyond_noise) : whole_after;
    // A noise floor read off a few replicates can exceed the error the folds show; beyond it there is then
    // nothing to judge, and the whole error's gain decides.
    const bool noise_covers = rule.beyond_noise && before == 0 && whole_before > 0;
    const bool gains = noise_covers ? whole_after <= (1.0 - rule.min_gain) * whole_before
                                    : before > 0 && after <= (1.0 - rule.min_gain) * before;
    const bool harmless_here = !change || ho.after <= (1.0 + rule.min_gain) * ho.before;
    const bool harmless = ho.other_folds == 0 || ho.other_after <= (1.0 + rule.min_gain) * ho.other_before;
    d.keep = gains && harmless_here && harmless;
    d.why = "held-out error " + num(ho.before) + " -> " + num(ho.after) + " (beyond the noise " +
            num(ho.before_beyond_noise) + " -> " + num(ho.after_beyond_noise) + ", noise " + num(ho.noise) +
            ")";
    const std::string measure = change == &ho.peak_change    ? "peak change error"
                                : change == &ho.curve_change ? "curve change error"
                                                             : "error";
    if (change)
        d.why += ", " + measure + " " + num(change->before) + " -> " + num(change->after) +
                 " (beyond the noise " + num(change->before_beyond_noise) + " -> " +
                 num(change->after_beyond_noise) + ", noise " + num(change->noise) + ")";
    d.why += " over " + std::to_string(ho.folds) + " fold(s) where the effect acts";
    if (ho.other_folds > 0)
        d.why += ", " + num(ho.other_before) + " -> " + num(ho.other_after) + " over " +
                 std::to_string(ho.other_folds) + " where it should change nothing";
    const std::string judged =
        noise_covers ? " (its noise estimate reaches it, so the whole " + measure + " is judged)"
                     : (rule.beyond_noise ? " beyond the noise" : "");
    d.why += std::string(": ") + (d.keep ? "kept" : "dropped") + " (needs a " + num(100 * rule.min_gain) +
             " % reduction of the " + measure + judged +
             (change ? ", no rise of the error over " + num(100 * rule.min_gain) + " % there" : "") +
             (ho.other_folds > 0 ? ", and no rise over " + num(100 * rule.min_gain) + " % elsewhere)" : ")");
    return d;
}

}  // namespace gmdem::analysis
