// The discrepancy analysis's second try of a curve-shape effect and the second selection of the condition
// effects (docs/discrepancy.md, what it does, step 5), on a dataset of the Johnson-Cook, Ramberg-Osgood
// family (tests/synthetic/hdpe_families.hpp): its temperature law and its pre-yield branch share no
// functional form with the bond laws. The lab programme with 3 replicates, temperature -0.8 %/C at the
// reference; the fits on the reduced strip.
#include <string>

#include <gtest/gtest.h>

#include "tests/synthetic/discrepancy_fixture.hpp"
#include "tests/synthetic/hdpe_families.hpp"

namespace {

using namespace gmdem::testing;
using nlohmann::json;

// Without the temperature effect the Ramberg-Osgood branch cannot follow curves whose level falls 0.8 % per
// C, so it is dropped at first and the temperature effect judged on the linear baseline; kept on its second
// try, on top of the temperature effect, it makes the analysis select the temperature effect again on top of
// it. Seeds 2, 5, 7, 8 and 9 of tests/validate/discrepancy_power.py take this path with the second selection
// standing.
TEST(DiscrepancySecondSelection, AShapeEffectKeptOnItsSecondTryHasTheConditionEffectsSelectedAgainOnTopOfIt) {
    using namespace families;
    const Design lab{.conditions = lab_programme(), .replicates = 3};
    json dataset = generate(Family::JohnsonCookRambergOsgood, {.temperature_per_C = -0.008}, lab, 7).dataset;
    dataset["name"] = "family-jc-temp-s7";
    const json r = run_discrepancy_in_process(discrepancy_job(dataset)).result;

    const json& branch = finding(r, "pre_yield_nonlinearity");
    ASSERT_TRUE(branch.contains("first_decision")) << r["findings"].dump(1);
    EXPECT_NE(branch["first_decision"].get<std::string>().find("dropped"), std::string::npos);
    EXPECT_TRUE(branch["on_top_of_conditions"]["kept"].get<bool>());

    const json& temp = finding(r, "temperature_dependence");
    ASSERT_TRUE(temp.is_object() && temp["kept"].get<bool>()) << r["candidates"].dump(1);
    EXPECT_EQ(temp["compared_with"], json::array({"pre_yield_nonlinearity"}));
    ASSERT_TRUE(temp.contains("first_pass")) << temp.dump(1);
    EXPECT_EQ(temp["first_pass"]["compared_with"], json::array());
    const json& passes = r["model_selection"]["passes"];
    EXPECT_TRUE(passes["second_stands"].get<bool>()) << passes.dump();
    EXPECT_LE(passes["error_second"].get<double>(), passes["error_first"].get<double>());
    // Judged on top of the branch, the temperature effect at least halves its held-out error, which it did
    // not on the linear baseline.
    EXPECT_LE(temp["heldout_error_after"].get<double>(), 0.5 * temp["heldout_error_before"].get<double>());
    EXPECT_LT(temp["heldout_error_after"].get<double>(),
              temp["first_pass"]["heldout_error_after"].get<double>());
    // The generator's d ln(peak) / dT at the reference lies within the stated 95 % interval.
    const json& c = temp["parameters"][0];
    ASSERT_EQ(c["name"], "temperature_coefficient_per_C");
    EXPECT_TRUE(c["interval_95"][0].get<double>() <= -0.008 && -0.008 <= c["interval_95"][1].get<double>())
        << c.dump();
    EXPECT_LT(r["error_rms"]["selected"].get<double>(), 0.25 * r["error_rms"]["baseline"].get<double>());
}

}  // namespace
