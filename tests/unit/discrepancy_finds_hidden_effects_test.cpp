// The discrepancy analysis, specified by what it must find (docs/discrepancy.md): synthetic measurements from
// an analytic HDPE law independent of the DEM engine (tests/synthetic/synthetic_hdpe.hpp), each hiding one
// effect (every other one off) in a realistic dataset (several conditions, 3 replicates, 1 % point noise,
// 2 % replicate scatter). The analysis must name that effect and nothing else, recover its size, and its
// extension must at least halve the held-out error. The DEM runs on a reduced specimen (3 mm x 8 mm strip).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/synthetic/discrepancy_fixture.hpp"
#include "tests/synthetic/synthetic_hdpe.hpp"

namespace {

using gmdem::testing::finding;
using gmdem::testing::named_effects;
using gmdem::testing::run_discrepancy_in_process;
using gmdem::testing::SyntheticCondition;
using gmdem::testing::SyntheticHdpe;
using nlohmann::json;

const std::vector<SyntheticCondition> kThreeSpeeds = {
    {5, 23, "MD", 3}, {50, 23, "MD", 3}, {500, 23, "MD", 3}};

json analyse(const SyntheticHdpe& h, const std::vector<SyntheticCondition>& conditions) {
    return run_discrepancy_in_process(
               gmdem::testing::discrepancy_job(gmdem::testing::synthetic_dataset(h, conditions)))
        .result;
}

double parameter(const json& f, const std::string& name) {
    for (const auto& p : f["parameters"])
        if (p["name"] == name) return p["value"].get<double>();
    return NAN;
}

// The extension at least halves the error on the conditions held out of its fit.
void expect_halves_heldout_error(const json& f) {
    ASSERT_TRUE(f.is_object());
    ASSERT_GT(f["heldout_folds"].get<int>(), 0);
    EXPECT_LE(f["heldout_error_after"].get<double>(), 0.5 * f["heldout_error_before"].get<double>())
        << f["decision"].get<std::string>();
}

// The measured peak of each test, read off the synthetic curves directly (not through the analysis).
std::vector<double> measured_peaks(const json& dataset) {
    std::vector<double> out;
    for (const auto& t : dataset["tests"]) {
        double peak = 0;
        for (const auto& r : t["curve"]["rows"]) peak = std::max(peak, r[1].get<double>());
        out.push_back(peak);
    }
    return out;
}

TEST(Discrepancy, BaselineShapedDataWithNoiseGivesNoFinding) {
    const json r = analyse(SyntheticHdpe{}, kThreeSpeeds);
    EXPECT_TRUE(r["findings"].empty()) << r["findings"].dump(1);
    EXPECT_TRUE(r["candidates"].empty()) << r["candidates"].dump(1);
    EXPECT_TRUE(r["unexplained"].empty()) << r["unexplained"].dump(1);
    // The replicate scatter is what the analysis measured as its noise floor.
    EXPECT_FALSE(r["noise_floor"]["source"].get<std::string>().starts_with("assumed"));
}

TEST(Discrepancy, RateDependenceIsNamedAloneAndItsExponentRecovered) {
    SyntheticHdpe h;
    h.rate_exponent = 0.06;  // 15 % per decade of speed (m ~ 0.03 to 0.1, docs/hdpe-facts.md)
    const json r = analyse(h, {{5, 23, "MD", 3}, {50, 23, "MD", 3}, {500, 23, "MD", 3}, {2, 23, "MD", 3}});
    EXPECT_EQ(named_effects(r), std::vector<std::string>{"rate_dependence"}) << r["candidates"].dump(1);
    EXPECT_TRUE(r["unexplained"].empty()) << r["unexplained"].dump(1);
    const json& f = finding(r, "rate_dependence");
    EXPECT_NEAR(parameter(f, "rate_exponent"), 0.06, 0.1 * 0.06);
    expect_halves_heldout_error(f);
    EXPECT_EQ(r["selected"]["bond_law"], "rate-dependent");
}

// The other search (NLopt's BOBYQA, options.fit_method) finds the same exponent.
TEST(Discrepancy, TheBobyqaSearchRecoversTheRateExponentToo) {
    SyntheticHdpe h;
    h.rate_exponent = 0.06;
    json job = gmdem::testing::discrepancy_job(gmdem::testing::synthetic_dataset(
        h, {{5, 23, "MD", 3}, {50, 23, "MD", 3}, {500, 23, "MD", 3}, {2, 23, "MD", 3}}));
    job["options"]["fit_method"] = "bobyqa";
    const json r = run_discrepancy_in_process(job).result;
    ASSERT_EQ(named_effects(r), std::vector<std::string>{"rate_dependence"}) << r["candidates"].dump(1);
    const json& f = finding(r, "rate_dependence");
    EXPECT_NEAR(parameter(f, "rate_exponent"), 0.06, 0.1 * 0.06);
    expect_halves_heldout_error(f);
}

TEST(Discrepancy, TemperatureDependenceIsNamedAloneAndItsCoefficientRecovered) {
    SyntheticHdpe h;
    h.temperature_coefficient_per_C = -0.008;  // -0.8 % per C (Amjadi & Fatemi 2020: 0.5 to 1 %)
    const json r = analyse(h, {{50, 0, "MD", 3}, {50, 23, "MD", 3}, {50, 40, "MD", 3}, {50, 60, "MD", 3}});
    EXPECT_EQ(named_effects(r), std::vector<std::string>{"temperature_dependence"})
        << r["candidates"].dump(1);
    EXPECT_TRUE(r["unexplained"].empty()) << r["unexplained"].dump(1);
    const json& f = finding(r, "temperature_dependence");
    EXPECT_NEAR(parameter(f, "temperature_coefficient_per_C"), -0.008, 0.1 * 0.008);
    expect_halves_heldout_error(f);
}

// Without replicates the noise under the held-out error is measured along each curve: the generator's point
// noise (1 % of the nominal yield force, whatever a test's own peak), not the assumed replicate floor.
TEST(Discrepancy, WithoutReplicatesTheHeldOutNoiseIsTheCurvesPointNoise) {
    SyntheticHdpe h;
    h.temperature_coefficient_per_C = -0.008;
    const std::vector<SyntheticCondition> temps = {{50, 0, "MD", 1},  {50, 10, "MD", 1}, {50, 23, "MD", 1},
                                                   {50, 30, "MD", 1}, {50, 40, "MD", 1}, {50, 50, "MD", 1},
                                                   {50, 60, "MD", 1}};
    const json dataset = gmdem::testing::synthetic_dataset(h, temps);
    const json r = run_discrepancy_in_process(gmdem::testing::discrepancy_job(dataset)).result;
    EXPECT_TRUE(r["noise_floor"]["source"].get<std::string>().starts_with("assumed"));
    const json* f = nullptr;
    for (const auto& c : r["candidates"])
        if (c["effect"] == "temperature_dependence") f = &c;
    ASSERT_NE(f, nullptr) << r["diagnosis"].dump(1);
    // Every condition but the reference one is held out: the RMS of noise_fraction x Fy / peak over them.
    const std::vector<double> peaks = measured_peaks(dataset);
    double ss = 0;
    int n = 0;
    for (std::size_t t = 0; t < temps.size(); ++t) {
        if (temps[t].temperature_C == 23) continue;
        const double e = h.noise_fraction * h.yield_strength_kN_per_m / peaks[t];
        ss += e * e;
        ++n;
    }
    const json& b = (*f)["heldout_beyond_noise"];
    EXPECT_NEAR(b["noise"].get<double>(), std::sqrt(ss / n), 0.2 * std::sqrt(ss / n)) << b.dump();
    EXPECT_LE(b["error_after"].get<double>(), (*f)["heldout_error_after"].get<double>());
    const double total = (*f)["heldout_error_before"].get<double>(), beyond = b["error_before"].get<double>();
    EXPECT_NEAR(beyond * beyond + std::pow(b["noise"].get<double>(), 2), total * total, 1e-9);
}

TEST(Discrepancy, AnisotropyIsNamedAloneAndTheMachineToCrossRatioRecovered) {
    SyntheticHdpe h;
    h.xmd_ratio = 0.85;  // XMD 15 % weaker than MD
    std::vector<SyntheticCondition> c;
    for (const char* dir : {"MD", "XMD"})
        for (double v : {5.0, 50.0, 500.0}) c.push_back({v, 23, dir, 3});
    const json dataset = gmdem::testing::synthetic_dataset(h, c);
    const json r = run_discrepancy_in_process(gmdem::testing::discrepancy_job(dataset)).result;
    EXPECT_EQ(named_effects(r), std::vector<std::string>{"anisotropy"}) << r["candidates"].dump(1);
    EXPECT_TRUE(r["unexplained"].empty()) << r["unexplained"].dump(1);
    expect_halves_heldout_error(finding(r, "anisotropy"));
    // The extension's specimen form scales a whole test: its a gives XMD/MD = (1 - a) / (1 + a) directly.
    const double a = finding(r, "anisotropy")["parameters"][0]["value"].get<double>();
    EXPECT_NEAR((1 - a) / (1 + a), 0.85, 0.03) << "a = " << a;
    // And the model, run, has the generator's XMD/MD peak ratio.
    const std::vector<double> peaks = measured_peaks(dataset);
    double md = 0, xmd = 0;
    for (std::size_t i = 0; i < peaks.size(); ++i) {
        const double model_peak = (1.0 + r["tests"][i]["selected"]["peak_error"].get<double>()) * peaks[i];
        (dataset["tests"][i]["direction"] == "XMD" ? xmd : md) += model_peak;
    }
    EXPECT_NEAR(xmd / md, 0.85, 0.03);
}

TEST(Discrepancy, PreYieldNonlinearityIsNamedAloneAndTheCurvatureRecovered) {
    SyntheticHdpe h;
    h.pre_yield_exponent = 3;  // initial tangent 3 x the secant to yield (Jeon & Yoo: n = 4 for HDPE)
    const json r = analyse(h, kThreeSpeeds);
    EXPECT_EQ(named_effects(r), std::vector<std::string>{"pre_yield_nonlinearity"})
        << r["candidates"].dump(1);
    EXPECT_TRUE(r["unexplained"].empty()) << r["unexplained"].dump(1);
    const json& f = finding(r, "pre_yield_nonlinearity");
    EXPECT_NEAR(parameter(f, "nonlinearity_exponent"), 3.0, 0.2 * 3.0);
    expect_halves_heldout_error(f);
    for (const auto& t :
         r["tests"]) {  // the linear baseline runs below the curved branch; the extension follows it
        EXPECT_LT(t["baseline"]["mean_residual_by_region"]["initial"].get<double>(), -0.1) << t.dump();
        EXPECT_LT(std::abs(t["selected"]["mean_residual_by_region"]["initial"].get<double>()), 0.04)
            << t.dump();
    }
}

TEST(Discrepancy, PostYieldDuctilityIsNamedAloneAndTheDrawingForceRecovered) {
    SyntheticHdpe h;
    h.drawing = true;  // draws at the yield force instead of breaking (yield drop off)
    const json r = analyse(h, kThreeSpeeds);
    EXPECT_EQ(named_effects(r), std::vector<std::string>{"post_yield_ductility"}) << r["candidates"].dump(1);
    EXPECT_TRUE(r["unexplained"].empty()) << r["unexplained"].dump(1);
    expect_halves_heldout_error(finding(r, "post_yield_ductility"));
    for (const auto& t : r["tests"]) {  // the baseline snaps (no force after the peak), the extension draws
        EXPECT_GT(std::abs(t["baseline"]["post_peak_force_error"].get<double>()), 0.8) << t.dump();
        EXPECT_LT(std::abs(t["selected"]["post_peak_force_error"].get<double>()), 0.05) << t.dump();
    }
}

TEST(Discrepancy, TwoHiddenEffectsAreBothNamed) {
    SyntheticHdpe h;
    h.rate_exponent = 0.06;
    h.pre_yield_exponent = 3;
    const json r = analyse(h, kThreeSpeeds);
    EXPECT_EQ(named_effects(r), (std::vector<std::string>{"pre_yield_nonlinearity", "rate_dependence"}))
        << r["candidates"].dump(1);
    EXPECT_NEAR(parameter(finding(r, "rate_dependence"), "rate_exponent"), 0.06, 0.15 * 0.06);
    EXPECT_EQ(r["selected"]["bond_law"], "elastoplastic+rate-dependent");
    EXPECT_LT(r["error_rms"]["selected"].get<double>(), 0.25 * r["error_rms"]["baseline"].get<double>());
}

// Two condition effects at once: the joint selection fits rate and temperature together, prefers the pair
// to either alone on the same folds, and judges each with the other present.
TEST(Discrepancy, TwoConditionEffectsAreSelectedJointlyWithBothSizesRecovered) {
    SyntheticHdpe h;
    h.rate_exponent = 0.04;
    h.temperature_coefficient_per_C = -0.008;
    const json r = analyse(
        h, {{5, 23, "MD", 3}, {50, 23, "MD", 3}, {500, 23, "MD", 3}, {50, 0, "MD", 3}, {50, 60, "MD", 3}});
    std::vector<std::string> named = named_effects(r);
    std::sort(named.begin(), named.end());
    ASSERT_EQ(named, (std::vector<std::string>{"rate_dependence", "temperature_dependence"}))
        << r["candidates"].dump(1);
    const json& sel = r["model_selection"];
    ASSERT_EQ(sel["models"].size(), 4u) << sel.dump(1);  // none, each alone, both
    EXPECT_EQ(sel["selected"].size(), 2u) << sel.dump(1);
    const double both = sel["models"][3]["heldout_error"].get<double>();  // mask 3: both effects
    for (const auto& m : sel["models"]) {
        if (m["effects"].size() == 1) {
            EXPECT_GT(m["heldout_error"].get<double>(), both) << m.dump();
        }
    }
    const json& rate = finding(r, "rate_dependence");
    const json& temp = finding(r, "temperature_dependence");
    EXPECT_TRUE(rate["kept"].get<bool>()) << rate["decision"];
    EXPECT_TRUE(temp["kept"].get<bool>()) << temp["decision"];
    EXPECT_EQ(rate["compared_with"], json::array({"temperature_dependence"}));
    EXPECT_EQ(temp["compared_with"], json::array({"rate_dependence"}));
    EXPECT_NEAR(parameter(rate, "rate_exponent"), 0.04, 0.2 * 0.04);
    EXPECT_NEAR(parameter(temp, "temperature_coefficient_per_C"), -0.008, 0.15 * 0.008);
    // Each hidden size lies within the 95 % interval the report states for it.
    const json& ri = rate["parameters"][0]["interval_95"];
    const json& ti = temp["parameters"][0]["interval_95"];
    EXPECT_TRUE(ri[0].get<double>() <= 0.04 && 0.04 <= ri[1].get<double>()) << ri;
    EXPECT_TRUE(ti[0].get<double>() <= -0.008 && -0.008 <= ti[1].get<double>()) << ti;
    EXPECT_LT(r["error_rms"]["selected"].get<double>(), 0.5 * r["error_rms"]["baseline"].get<double>());
}

TEST(Discrepancy, AnEffectOutsideTheVocabularyComesBackUnexplainedWithWhereItIs) {
    SyntheticHdpe h;
    h.toe_strain = 0.02;  // grip slack: a concave-up start that no bond law of the vocabulary produces
    const json r = analyse(h, kThreeSpeeds);
    EXPECT_TRUE(r["findings"].empty()) << r["findings"].dump(1);
    ASSERT_FALSE(r["unexplained"].empty());
    const json& u = r["unexplained"][0];
    EXPECT_EQ(u["where"]["region"], "initial");
    EXPECT_GT(u["evidence"]["mean_residual_fraction_of_peak"].get<double>(),
              0.0);                                   // the model is above the data
    EXPECT_LT(u["where"]["to"].get<double>(), 0.12);  // before the yield point
}

TEST(Discrepancy, AReducedSpecimenRunsTheFitsOnlyWhenItReproducesTheFullOne) {
    SyntheticHdpe h;
    h.rate_exponent = 0.06;
    const json dataset = gmdem::testing::synthetic_dataset(h, kThreeSpeeds);
    json job = gmdem::testing::discrepancy_job(dataset);
    job["tensile"]["specimen"]["length_mm"] = 12;  // the "full" specimen: a longer strip
    job["fit_tensile"] = gmdem::testing::small_strip_template();
    const json r = run_discrepancy_in_process(job).result;
    ASSERT_TRUE(r.contains("fit_specimen"));
    EXPECT_TRUE(r["fit_specimen"]["used_for_fits"].get<bool>()) << r["fit_specimen"].dump(1);
    EXPECT_EQ(named_effects(r), std::vector<std::string>{"rate_dependence"});
    // A reduced specimen that does not reproduce the full one (half the width, so twice the edge effect) is
    // refused, and every fit runs on the full specimen.
    job["fit_tensile"]["specimen"]["width_mm"] = 1.0;
    job["options"]["reduced_tolerance"] = 0.01;
    const json refused = run_discrepancy_in_process(job).result;
    EXPECT_FALSE(refused["fit_specimen"]["used_for_fits"].get<bool>()) << refused["fit_specimen"].dump(1);
    EXPECT_EQ(named_effects(refused), std::vector<std::string>{"rate_dependence"});
}

TEST(Discrepancy, ThePapersThreeSummaryValuesCannotNameACause) {
    std::ifstream in(std::string(GMDEM_SOURCE_DIR) + "/schemas/datasets/meidani2017-layfield-hdpe.json");
    ASSERT_TRUE(in) << "the shipped dataset is missing";
    const json dataset = json::parse(in);
    json job = gmdem::testing::discrepancy_job(dataset);
    job["puncture"] = json::parse(R"({
      "specimen": {"shape": "astm-d4833-disc", "sphere_diameter_mm": 0.3, "layers": 1, "scale": 0.2},
      "loading": {"method": "dynamic", "numerical_speed_mm_s": 2000, "max_displacement_mm": 8, "stop_force_fraction": 0.3},
      "probe": {"diameter_mm": 1.6, "chamfer_mm": 0.16}, "numerics": {"threads": 1}})");
    const json r = run_discrepancy_in_process(job).result;
    EXPECT_TRUE(r["findings"].empty()) << r["findings"].dump(1);
    EXPECT_TRUE(r["noise_floor"]["source"].get<std::string>().starts_with("assumed"));
    const std::string support = r["data_support"].dump();
    for (const char* why :
         {"No replicates", "Summary values only", "rate_dependence cannot", "anisotropy cannot"})
        EXPECT_NE(support.find(why), std::string::npos) << why << " missing from " << support;
}

}  // namespace

TEST(Discrepancy, RunningSeveralDemRunsAtOnceChangesNothingInTheReport) {
    // options.parallel_runs: the same runs, prefetched on threads (TestSimulator::prefetch), the same report.
    SyntheticHdpe h;
    h.rate_exponent = 0.06;
    json job = gmdem::testing::discrepancy_job(
        gmdem::testing::synthetic_dataset(h, {{5, 23, "MD", 3}, {50, 23, "MD", 3}, {500, 23, "MD", 3}}));
    const json one = run_discrepancy_in_process(job).result;
    job["options"]["parallel_runs"] = 3;
    const json three = run_discrepancy_in_process(job).result;
    for (const char* k : {"findings", "selected", "tests", "unexplained", "diagnosis", "error_rms"})
        EXPECT_EQ(one[k], three[k]) << k;
    EXPECT_EQ(one["provenance"]["runs"], three["provenance"]["runs"]);
    EXPECT_EQ(named_effects(three), std::vector<std::string>{"rate_dependence"});
}

// The rate law reads the strain rate of the full-size test, lab speed over the gauge length / scale. A
// "reduced" strip declared as the half-scale copy of a 16 x 6 mm one has the 8 x 3 mm strip's spheres, so
// the two match at the baseline (which reads no rate) to the digit; but it reads half the strain rate (12 mm
// against 6 mm of gauge), so at the rate model its peak falls by 2^-m against the strip's. The rate effect
// it selected is refitted on the strip.
TEST(Discrepancy, AReducedSpecimenThatStopsMatchingAtTheSelectedModelHasItRefittedOnTheFullOne) {
    SyntheticHdpe h;
    h.rate_exponent = 0.06;
    json job = gmdem::testing::discrepancy_job(gmdem::testing::synthetic_dataset(h, kThreeSpeeds));
    job["fit_tensile"] = gmdem::testing::small_strip_template();
    job["fit_tensile"]["specimen"].update(
        {{"length_mm", 16}, {"width_mm", 6}, {"grip_length_mm", 2}, {"scale", 0.5}});
    job["options"]["reduced_tolerance"] = 0.03;
    const json r = run_discrepancy_in_process(job).result;
    const json& fs = r["fit_specimen"];
    ASSERT_TRUE(fs["checks"][0]["passed"].get<bool>()) << fs.dump(1);
    EXPECT_LT(fs["checks"][0]["curve_nrmse"].get<double>(), 1e-9) << fs.dump(1);
    ASSERT_TRUE(fs.contains("selected_model_checks")) << fs.dump(1);
    EXPECT_FALSE(fs["selected_model_passed"].get<bool>()) << fs.dump(1);
    ASSERT_TRUE(fs.contains("selected_refit_on_full")) << fs.dump(1);
    // The values found on the half-rate copy leave the strip's peaks 2^m off the data: the refit, on the
    // strip, fits closer and stands.
    const json& refit = fs["selected_refit_on_full"];
    EXPECT_TRUE(refit["kept"].get<bool>()) << refit.dump(1);
    EXPECT_LT(refit["error_refitted"].get<double>(), refit["error_with_values_on_reduced"].get<double>())
        << refit.dump(1);
    EXPECT_EQ(named_effects(r), std::vector<std::string>{"rate_dependence"}) << r["candidates"].dump(1);
    // The reduced specimen's peak at its exponent sits 2^-m below the strip's at every speed.
    for (const auto& c : fs["selected_model_checks"])
        EXPECT_NEAR(1 + c["peak_difference"].get<double>(), std::pow(2.0, -0.06), 0.01) << c.dump();
    // Refitted on the strip, the exponent is the data's; the selected model follows the data at every speed.
    EXPECT_NEAR(r["selected"]["parameters"]["rate_exponent_strength"].get<double>(), 0.06, 0.1 * 0.06)
        << r["selected"].dump(1);
    for (const auto& t : r["tests"]) EXPECT_LT(t["selected"]["peak_error"].get<double>(), 0.05) << t.dump();
}

TEST(Discrepancy, AFullSizeDogBoneOffersItsHalfScaleCopyToTheFitsAndChecksIt) {
    // No fit_tensile on a full-size astm-d6693-iv: the fits are offered the half-scale copy, checked at the
    // baseline like a given fit_tensile (docs/discrepancy.md). Coarse 0.6 mm spheres keep the test short.
    json job = gmdem::testing::discrepancy_job(
        gmdem::testing::synthetic_dataset(SyntheticHdpe{}, {{50, 23, "MD", 1}}));
    job["tensile"] = {{"specimen", {{"shape", "astm-d6693-iv"}, {"sphere_diameter_mm", 0.6}, {"layers", 1}}},
                      {"loading", {{"method", "fire"}, {"max_strain", 0.3}}},
                      {"numerics", {{"threads", 1}}}};
    const json r = run_discrepancy_in_process(job).result;
    ASSERT_TRUE(r.contains("fit_specimen")) << r.dump(1).substr(0, 2000);
    EXPECT_TRUE(r["fit_specimen"]["automatic"].get<bool>());
    ASSERT_EQ(r["fit_specimen"]["checks"].size(), 1u);
    const json& check = r["fit_specimen"]["checks"][0];
    // the half-scale dog bone has the full one's strain field: its curve per width stays close
    EXPECT_GT(check["curve_nrmse"].get<double>(), 0.0) << check.dump();  // two different specimens ran
    EXPECT_LT(check["curve_nrmse"].get<double>(), 0.1) << check.dump();
    EXPECT_EQ(r["fit_specimen"]["used_for_fits"].get<bool>(), check["passed"].get<bool>());
    job["options"]["automatic_fit_specimen"] = false;
    EXPECT_FALSE(run_discrepancy_in_process(job).result.contains("fit_specimen"));
}
