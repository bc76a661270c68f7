// The whole discrepancy analysis, end to end, on datasets of laws written apart from the bond laws: the
// Johnson-Cook, Ramberg-Osgood family of tests/synthetic/hdpe_families.hpp (rate 1 + C ln(v / v_ref),
// temperature 1 - T*^m, a Ramberg-Osgood pre-yield branch), the lab programme with 3 replicates at 3 %
// scatter and point noise, on the reduced strip. The fast subset of tests/validate/discrepancy_power.py
// (docs/discrepancy.md, "End to end on the three families"): seeds 1 and 2 of each case, and the Eyring
// family's XMD dataset of seed 3, whose yield drop the bilinear bond cannot follow, so the anisotropy is
// kept only when its gain is judged on the peak change (docs/discrepancy.md, "The gain measure"), and its
// rate dataset of seed 1, whose curve change error the rate extension raised while its runs' masses did not
// follow the bond stiffness (docs/discrepancy.md, "Scaled models and inertia"). Each
// hidden condition effect is named alone among the condition effects and kept, its held-out curve change
// error falls by at least a fifth beyond the noise, and its fitted size's 95 % interval holds the size the
// generator's noise-free peak factors project onto the extension's form (tests/synthetic/projected_size.hpp);
// nothing hidden, no condition effect is named.
#include <cmath>
#include <ostream>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "tests/synthetic/discrepancy_fixture.hpp"
#include "tests/synthetic/hdpe_families.hpp"
#include "tests/synthetic/projected_size.hpp"

namespace gmdem::testing::families {
void PrintTo(Family f, std::ostream* os) {
    *os << '"' << family_name(f) << '"';
}
}  // namespace gmdem::testing::families

namespace {

using namespace gmdem::testing;
using namespace gmdem::testing::families;
using nlohmann::json;

const std::set<std::string> kConditionEffects = {"rate_dependence", "temperature_dependence", "anisotropy"};

TEST(DiscrepancyIndependentLaw, TheProjectionReturnsTheSizesOfFactorsInTheExtensionsOwnForms) {
    const auto exact = [](const Condition& c) {
        return std::pow(c.speed_mm_min / kRefSpeed, 0.03) *
               (1 - 0.008 * (c.temperature_C - kRefTemperature)) * (c.direction == "XMD" ? 0.9 / 1.1 : 1.0);
    };
    const std::vector<Condition> lab = lab_programme();
    EXPECT_NEAR(projected_size("rate_dependence", exact, lab), 0.03, 1e-12);
    EXPECT_NEAR(projected_size("temperature_dependence", exact, lab), -0.008, 1e-9);
    EXPECT_NEAR(projected_size("anisotropy", exact, lab), 0.1, 1e-12);
}

struct Case {
    const char* name;
    Effects effects;
    const char* hidden;  // "" for none
    std::vector<double> speeds;
};

// Readable parameters in the test's listing (ctest names carry them).
void PrintTo(const Case& c, std::ostream* os) {
    *os << c.name;
}

class DiscrepancyIndependentLawCase : public ::testing::TestWithParam<std::tuple<Family, Case, unsigned>> {};

TEST_P(DiscrepancyIndependentLawCase, TheHiddenConditionEffectAloneIsNamedKeptAndSizedWithinItsInterval) {
    const auto& [family, c, seed] = GetParam();
    const Design lab{.conditions = lab_programme(c.speeds), .replicates = 3};
    json dataset = generate(family, c.effects, lab, seed).dataset;
    dataset["name"] = std::string("family-") + c.name + "-s" + std::to_string(seed);
    const json r = run_discrepancy_in_process(discrepancy_job(dataset)).result;

    std::vector<std::string> named;
    for (const std::string& e : named_effects(r))
        if (kConditionEffects.count(e)) named.push_back(e);
    const std::string hidden = c.hidden;
    EXPECT_EQ(named, hidden.empty() ? std::vector<std::string>{} : std::vector<std::string>{hidden})
        << r["candidates"].dump(1);
    if (hidden.empty()) return;
    const json& f = finding(r, hidden);
    ASSERT_TRUE(f.is_object()) << r["findings"].dump(1);
    EXPECT_TRUE(f["kept"].get<bool>()) << f["decision"];
    // What a condition effect predicts, how the held-out curves change from the reference condition's, it
    // predicts closer than the model without it: by at least min_gain beyond the noise.
    const json& change = f["heldout_curve_change"];
    ASSERT_GT(change["tests"].get<int>(), 0) << change.dump();
    EXPECT_LE(change["beyond_noise_after"].get<double>(), 0.8 * change["beyond_noise_before"].get<double>())
        << change.dump();
    const json& p = f["parameters"][0];
    const double truth = projected_size(
        hidden, [&](const Condition& k) { return condition_factor(family, c.effects, k); }, lab.conditions);
    EXPECT_LE(p["interval_95"][0].get<double>(), truth) << p.dump() << " against " << truth;
    EXPECT_GE(p["interval_95"][1].get<double>(), truth) << p.dump() << " against " << truth;
}

const std::vector<double> kThreeSpeeds = {5, 50, 500}, kSevenSpeeds = {0.5, 2, 5, 20, 50, 200, 500};

INSTANTIATE_TEST_SUITE_P(
    JohnsonCookRambergOsgood, DiscrepancyIndependentLawCase,
    ::testing::Combine(
        ::testing::Values(Family::JohnsonCookRambergOsgood),
        ::testing::Values(Case{"null", {}, "", kThreeSpeeds},
                          Case{"temp", {.temperature_per_C = -0.008}, "temperature_dependence", kThreeSpeeds},
                          Case{"xmd", {.xmd = -0.10}, "anisotropy", kThreeSpeeds},
                          Case{"rate", {.rate_per_decade = 0.05}, "rate_dependence", kSevenSpeeds}),
        ::testing::Values(1u, 2u)),
    [](const auto& info) {
        return std::string(std::get<1>(info.param).name) + "_seed" + std::to_string(std::get<2>(info.param));
    });

INSTANTIATE_TEST_SUITE_P(
    EyringNecking, DiscrepancyIndependentLawCase,
    ::testing::Values(
        std::make_tuple(Family::EyringNecking, Case{"xmd", {.xmd = -0.10}, "anisotropy", kThreeSpeeds}, 3u),
        std::make_tuple(Family::EyringNecking,
                        Case{"rate", {.rate_per_decade = 0.05}, "rate_dependence", kSevenSpeeds}, 1u)),
    [](const auto& info) {
        return std::string(std::get<1>(info.param).name) + "_seed" + std::to_string(std::get<2>(info.param));
    });

}  // namespace
