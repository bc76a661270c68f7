// The discrepancy analysis's keep rule (engine/analysis/keep_rule.hpp) on held-out errors made by hand,
// against the rule as docs/discrepancy.md states it: a fifth off the error beyond the noise where the effect
// acts, no rise of a fifth elsewhere, the information criterion where nothing can be held out.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/analysis/keep_rule.hpp"

using namespace gmdem::analysis;

namespace {

// A condition effect over 8 folds, 4 others unchanged; its peak change error before -> after, with noise.
HeldOut condition_held_out(double before, double after, double noise) {
    HeldOut h;
    h.folds = 8;
    h.before = 0.030;
    h.after = 0.028;
    h.other_folds = 4;
    h.other_before = h.other_after = 0.025;
    auto beyond = [&](double e) { return e > noise ? std::sqrt(e * e - noise * noise) : 0.0; };
    h.peak_change = {.tests = 24,
                     .before = before,
                     .after = after,
                     .before_beyond_noise = beyond(before),
                     .after_beyond_noise = beyond(after),
                     .noise = noise};
    return h;
}

}  // namespace

TEST(KeepRule, AFifthOffThePeakChangeErrorBeyondTheNoiseKeepsAConditionEffect) {
    const KeepRule rule;
    // Beyond a noise of 0.03: 0.05 -> 0.0387 (22 %) is kept, 0.05 -> 0.0424 (15 %) is not.
    EXPECT_TRUE(keep_decision(rule, condition_held_out(0.0583, 0.0490, 0.03), 0, true).keep);
    EXPECT_FALSE(keep_decision(rule, condition_held_out(0.0583, 0.0520, 0.03), 0, true).keep);
}

TEST(KeepRule, WhereTheNoiseEstimateReachesTheErrorTheWholeErrorDecides) {
    const KeepRule rule;
    // The noise estimate 0.042 exceeds the whole error 0.035: nothing lies beyond it, so the whole error's
    // fall decides, 23 % kept and 14 % dropped.
    const KeepDecision kept = keep_decision(rule, condition_held_out(0.035, 0.027, 0.042), 0, true);
    EXPECT_TRUE(kept.keep);
    EXPECT_NE(kept.why.find("noise estimate reaches it"), std::string::npos) << kept.why;
    EXPECT_FALSE(keep_decision(rule, condition_held_out(0.035, 0.030, 0.042), 0, true).keep);
    // An error that was 0 before leaves nothing to gain either way.
    EXPECT_FALSE(keep_decision(rule, condition_held_out(0.0, 0.0, 0.042), 0, true).keep);
}

TEST(KeepRule, ARiseOfAFifthWhereTheEffectShouldChangeNothingDropsItWhateverItsGain) {
    const KeepRule rule;
    HeldOut h = condition_held_out(0.0583, 0.0300, 0.03);
    EXPECT_TRUE(keep_decision(rule, h, 0, true).keep);
    h.other_after = 1.25 * h.other_before;
    EXPECT_FALSE(keep_decision(rule, h, 0, true).keep);
    h = condition_held_out(0.0583, 0.0300, 0.03);
    h.after = 1.25 * h.before;  // the curve error where it acts rises by a quarter
    EXPECT_FALSE(keep_decision(rule, h, 0, true).keep);
}

TEST(KeepRule, ACurveShapeEffectIsJudgedOnItsHeldOutErrorNotAChangeError) {
    const KeepRule rule;
    HeldOut h = condition_held_out(0.0583, 0.0583, 0.03);  // no peak change gain at all
    h.before = 0.10;
    h.after = 0.05;
    h.noise = 0.02;
    h.before_beyond_noise = std::sqrt(0.10 * 0.10 - 0.02 * 0.02);
    h.after_beyond_noise = std::sqrt(0.05 * 0.05 - 0.02 * 0.02);
    EXPECT_TRUE(keep_decision(rule, h, 0, false).keep);
    EXPECT_FALSE(keep_decision(rule, h, 0, true).keep);
}

TEST(KeepRule, WithTheTotalMeasureTheWholeErrorIsJudgedAndTheNoiseIgnored) {
    KeepRule rule;
    rule.beyond_noise = false;
    // Beyond the noise 0.05 -> 0.0387 (22 %), but whole 0.0583 -> 0.0490 (16 %): dropped on the whole error.
    EXPECT_FALSE(keep_decision(rule, condition_held_out(0.0583, 0.0490, 0.03), 0, true).keep);
    EXPECT_TRUE(keep_decision(rule, condition_held_out(0.0583, 0.0460, 0.03), 0, true).keep);
}

TEST(KeepRule, WithNoFoldToHoldOutTheInformationCriterionDecides) {
    const KeepRule rule;
    const HeldOut none;
    EXPECT_TRUE(keep_decision(rule, none, -12.0, true).keep);
    const KeepDecision d = keep_decision(rule, none, -5.0, true);
    EXPECT_FALSE(d.keep);
    EXPECT_NE(d.why.find("not validated on held-out data"), std::string::npos) << d.why;
}
