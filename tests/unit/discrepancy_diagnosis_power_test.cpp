// The discrepancy diagnosis on datasets of three HDPE laws it has no term for
// (tests/synthetic/hdpe_families.hpp), a fast subset of make validate's power table
// (tests/validate/diagnosis_power_test.cpp): it names no condition effect the data do not hold, and names
// HDPE-sized ones the design can resolve.
#include <gtest/gtest.h>

#include "tests/synthetic/diagnosis_power.hpp"

using namespace gmdem;
using namespace gmdem::testing;
using families::Family;

namespace {

const Family kFamilies[] = {Family::EyringNecking, Family::CowperSymondsVoce,
                            Family::JohnsonCookRambergOsgood};
const char* kConditionEffects[] = {"rate_dependence", "temperature_dependence", "anisotropy"};

const analysis::SimulatedTest& base() {
    static const analysis::SimulatedTest b = paper_model_strip_curve();
    return b;
}

}  // namespace

TEST(DiagnosisPower, DataWithoutConditionEffectsNameNoneOfThemInAnyFamily) {
    for (Family f : kFamilies)
        for (int replicates : {3, 1}) {
            const Tally t =
                tally(f, {}, {.conditions = lab_programme(), .replicates = replicates}, 60, 7, base());
            for (const char* e : kConditionEffects)
                EXPECT_LE(t.share(e), 0.05)
                    << families::family_name(f) << ", " << replicates << " replicates: " << e;
        }
}

TEST(DiagnosisPower, HdpeSizedTemperatureAndDirectionEffectsAreNamedWithThreeReplicates) {
    const families::Design lab{.conditions = lab_programme(), .replicates = 3};
    for (Family f : kFamilies) {
        const Tally temp = tally(f, {.temperature_per_C = -0.005}, lab, 40, 11, base());
        EXPECT_GE(temp.share("temperature_dependence"), 0.9) << families::family_name(f);
        EXPECT_LE(temp.share("rate_dependence"), 0.05) << families::family_name(f);
        const Tally xmd = tally(f, {.xmd = -0.10}, lab, 40, 13, base());
        EXPECT_GE(xmd.share("anisotropy"), 0.9) << families::family_name(f);
        EXPECT_LE(xmd.share("temperature_dependence"), 0.05) << families::family_name(f);
    }
}

TEST(DiagnosisPower, AFivePercentPerDecadeRateEffectIsNamedOverSevenSpeeds) {
    const families::Design wide{.conditions = lab_programme({0.5, 2, 5, 20, 50, 200, 500}), .replicates = 3};
    for (Family f : kFamilies) {
        const Tally t = tally(f, {.rate_per_decade = 0.05}, wide, 40, 17, base());
        EXPECT_GE(t.share("rate_dependence"), 0.9) << families::family_name(f);
        EXPECT_GE(t.rate_covered, 36) << families::family_name(f);  // its 95 % interval holds the true size
    }
}

TEST(DiagnosisPower, ATwoPercentPerDecadeRateEffectIsNamedOverFourDecadesButNoTestCanOnThreeSpeeds) {
    // On 5, 50 and 500 mm/min the most powerful test of the peaks, with the scatter known, names a
    // 2 %/decade effect in about a sixth of the datasets (expected z 1.6); over nine speeds in half-decade
    // steps (expected z 4.4) the diagnosis names it nearly as often as that test.
    const families::Design lab{.conditions = lab_programme(), .replicates = 3};
    const families::Design widest{.conditions = lab_programme({0.5, 1.6, 5, 16, 50, 160, 500, 1600, 5000}),
                                  .replicates = 3};
    for (Family f : kFamilies) {
        const Tally narrow = tally(f, {.rate_per_decade = 0.02}, lab, 100, 23, base());
        EXPECT_LE(narrow.ideal_rate_share(), 0.33) << families::family_name(f);
        EXPECT_LE(narrow.share("rate_dependence"), narrow.ideal_rate_share() + 0.05)
            << families::family_name(f);
        const Tally wide = tally(f, {.rate_per_decade = 0.02}, widest, 100, 23, base());
        EXPECT_GE(wide.share("rate_dependence"), 0.85) << families::family_name(f);
        EXPECT_GE(wide.ideal_rate_share(), 0.90) << families::family_name(f);
        EXPECT_GE(wide.rate_covered, 88)
            << families::family_name(f);  // its 95 % interval holds the true size
    }
}

TEST(DiagnosisPower, WithoutReplicatesTheResidualsSetTheScatterAndAStrongTrendIsStillNamed) {
    // One test per condition: no replicate scatter to measure, so the fit's residuals stand in for it.
    for (Family f : kFamilies) {
        const Tally t = tally(f, {.temperature_per_C = -0.008},
                              {.conditions = lab_programme(), .replicates = 1}, 40, 19, base());
        EXPECT_GE(t.share("temperature_dependence"), 0.85) << families::family_name(f);
    }
}
