#pragma once
// How often the discrepancy diagnosis (engine/analysis/discrepancy_diagnosis.hpp) names each effect over many
// datasets of the generator families (hdpe_families.hpp): its detection power where an effect is hidden and
// its false alarms where none is, and how often its interval for an effect's size holds the true one.
//
// No DEM run per dataset: the baseline is one quasi-static run of the paper's model on the reduced strip,
// scaled to each dataset's reference condition (peak and strain at peak), which is what a converged
// calibration of the paper's law does there (its curve scales with Cn and Cn / E_i). The paper's law does
// not read speed, temperature or direction, so that curve is the model's for every test.
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <boost/math/distributions/normal.hpp>
#include <nlohmann/json.hpp>

#include "engine/analysis/discrepancy_diagnosis.hpp"
#include "engine/analysis/measured_dataset.hpp"
#include "engine/analysis/test_comparison.hpp"
#include "engine/analysis/test_simulation.hpp"
#include "tests/synthetic/discrepancy_fixture.hpp"
#include "tests/synthetic/hdpe_families.hpp"

namespace gmdem::testing {

// The paper's model on the reduced strip (discrepancy_fixture.hpp), FIRE-loaded as the analysis's fits are.
inline analysis::SimulatedTest paper_model_strip_curve() {
    const auto sets = shipped_parameter_sets();
    nlohmann::json tmpl = small_strip_template();
    tmpl["loading"]["method"] = "fire";
    analysis::TestSimulator sim({{"tensile", tmpl}, {"puncture", nullptr}},
                                analysis::make_child_preparer(&shipped_schemas(), sets), one_thread_runner());
    const nlohmann::json one = families::generate(families::Family::JohnsonCookRambergOsgood, {},
                                                  {.conditions = {{}}, .replicates = 1}, 1)
                                   .dataset;
    const analysis::MeasuredDataset d = analysis::parse_measured_dataset(one, true);
    const auto set = sets("meidani2017-hdpe", std::nullopt);
    if (!set) throw std::runtime_error("schemas/parameter-sets/meidani2017-hdpe.json is missing");
    const nlohmann::json params =
        set->document.contains("parameters") ? set->document.at("parameters") : set->document;
    return sim.simulate(d, d.groups[d.reference_group], params, "paper model, reduced strip");
}

// One dataset's diagnosis: which effects it names, and each condition effect's estimate and interval.
struct DiagnosisOutcome {
    std::map<std::string, bool> named;  // effect name -> named
    std::map<std::string, double> t;    // effect name -> t where assessable
    bool rate_interval_holds = true, temperature_interval_holds = true, direction_interval_holds = true;
    bool ideal_names_rate = false;  // the known-scatter test below names a rate effect
};

// Least-squares slopes of ln(true peak) on the design's conditions, the sizes the diagnosis estimates: per
// decade of speed, per C, and ln(XMD / MD), each fitted with the others as the diagnosis fits them.
struct ProjectedEffects {
    double rate = 0, temperature = 0, direction = 0;
};

// Least squares of ln(peak) on the design's conditions (intercept, log10 speed, temperature, XMD: the
// diagnosis's terms for one test kind), with (X^T X)^-1's rate entry for the slope's standard error.
struct ConditionRegression {
    ProjectedEffects b;
    double rate_variance_factor = 0;  // (X^T X)^-1 at the rate term: the slope's variance per unit scatter
};

inline ConditionRegression regress_peaks(const analysis::MeasuredDataset& d,
                                         const std::vector<double>& peak) {
    const bool rate = d.distinct_speeds("tensile").size() >= 2,
               temp = d.distinct_temperatures("tensile").size() >= 2,
               dir = d.distinct_directions("tensile").size() >= 2;
    const int p = 1 + rate + temp + dir, n = static_cast<int>(d.tests.size());
    Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, p);
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i) {
        const auto& t = d.tests[static_cast<std::size_t>(i)];
        int c = 0;
        X(i, c++) = 1;
        if (rate) X(i, c++) = std::log10(t.speed_mm_min);
        if (temp) X(i, c++) = t.temperature_C;
        if (dir) X(i, c++) = t.direction == "XMD" ? 1.0 : 0.0;
        y(i) = std::log(peak[static_cast<std::size_t>(i)]);
    }
    const Eigen::VectorXd b = X.colPivHouseholderQr().solve(y);
    ConditionRegression r;
    int c = 1;
    if (rate) {
        r.b.rate = b(c);
        r.rate_variance_factor = (X.transpose() * X).inverse()(c, c);
        ++c;
    }
    if (temp) r.b.temperature = b(c++);
    if (dir) r.b.direction = b(c++);
    return r;
}

inline ProjectedEffects project(const analysis::MeasuredDataset& d, const std::vector<double>& true_peak) {
    return regress_peaks(d, true_peak).b;
}

// The yardstick for the diagnosis's rate power: the same regression on the measured peaks, tested with the
// generator's own scatter known (sd `scatter` in ln units) instead of estimated, two-sided at false-alarm
// rate alpha. With Gaussian scatter the two-sided z test is the most powerful unbiased test of a normal
// linear model's coefficient (Lehmann & Romano, Testing Statistical Hypotheses, ch. 4): no test of the
// peaks, the diagnosis's included, is expected to name the effect more often.
inline bool ideal_test_names_rate(const analysis::MeasuredDataset& d, double scatter, double alpha) {
    if (d.distinct_speeds("tensile").size() < 2) return false;
    std::vector<double> peak;
    for (const auto& t : d.tests) peak.push_back(t.peak);
    const ConditionRegression r = regress_peaks(d, peak);
    const double z = r.b.rate / (scatter * std::sqrt(r.rate_variance_factor));
    const double needed = boost::math::quantile(boost::math::complement(boost::math::normal(), alpha / 2));
    return std::abs(z) >= needed;
}

inline DiagnosisOutcome diagnose_generated(const families::Generated& g, const analysis::SimulatedTest& base,
                                           const analysis::DiagnosisOptions& opts = {},
                                           double replicate_cv = families::Design{}.replicate_cv) {
    using namespace analysis;
    const MeasuredDataset d = parse_measured_dataset(g.dataset, true);
    // The calibration's effect: the model's curve scaled to the reference condition's mean peak and strain.
    const ConditionGroup& ref = d.groups[d.reference_group];
    double peak = 0, x_peak = 0;
    for (std::size_t i : ref.tests) {
        peak += d.tests[i].peak / static_cast<double>(ref.tests.size());
        x_peak += d.tests[i].x_at_peak / static_cast<double>(ref.tests.size());
    }
    const CurveFeatures bf = curve_features(base.curve);
    SimulatedTest model = base;
    for (double& x : model.curve.x) x *= x_peak / bf.x_at_peak;
    for (double& y : model.curve.y) y *= peak / bf.peak;
    std::vector<TestComparison> cmp;
    for (std::size_t i = 0; i < d.tests.size(); ++i) cmp.push_back(compare_test(d.tests[i], i, model));
    const NoiseFloor noise = noise_floor(d);
    const std::set<Effect> all(all_effects().begin(), all_effects().end());
    const Diagnosis diag = diagnose(d, cmp, noise, opts, all);
    DiagnosisOutcome out;
    out.ideal_names_rate = ideal_test_names_rate(d, replicate_cv, opts.false_alarm_rate);
    const ProjectedEffects truth = project(d, g.true_peak_kN_m);
    for (const auto& row : diag.tested) {
        const std::string name = row["effect"];
        out.named[name] = row["found"].get<bool>();
        if (!row["assessable"].get<bool>()) continue;
        out.t[name] = row["t"];
        // The report's 95 % interval for the size, against the size the noise-free data project onto the
        // diagnosis's terms.
        const auto& iv = row["size_interval_95"];
        auto holds = [&](double true_size) {
            return iv.is_array() && iv[0].get<double>() <= true_size && true_size <= iv[1].get<double>();
        };
        if (name == "rate_dependence") out.rate_interval_holds = holds(truth.rate / std::log(10.0));
        if (name == "temperature_dependence") out.temperature_interval_holds = holds(truth.temperature);
        if (name == "anisotropy") out.direction_interval_holds = holds(std::exp(truth.direction));
    }
    return out;
}

// Counts over n datasets of one family, effect set and design (seeds first_seed, first_seed + 1, ...).
struct Tally {
    int datasets = 0;
    std::map<std::string, int> named;
    int rate_covered = 0, temperature_covered = 0, direction_covered = 0;
    int ideal_rate_named = 0;  // datasets whose rate effect the known-scatter test names
    double ideal_rate_share() const { return datasets == 0 ? 0.0 : double(ideal_rate_named) / datasets; }
    double share(const std::string& effect) const {
        const auto it = named.find(effect);
        return datasets == 0 || it == named.end() ? 0.0 : static_cast<double>(it->second) / datasets;
    }
};

inline Tally tally(families::Family f, const families::Effects& e, const families::Design& d, int n,
                   unsigned first_seed, const analysis::SimulatedTest& base,
                   const analysis::DiagnosisOptions& opts = {}) {
    Tally t;
    for (int k = 0; k < n; ++k) {
        const DiagnosisOutcome o =
            diagnose_generated(families::generate(f, e, d, first_seed + k), base, opts, d.replicate_cv);
        ++t.datasets;
        t.ideal_rate_named += o.ideal_names_rate;
        for (const auto& [name, found] : o.named) t.named[name] += found ? 1 : 0;
        t.rate_covered += o.rate_interval_holds;
        t.temperature_covered += o.temperature_interval_holds;
        t.direction_covered += o.direction_interval_holds;
    }
    return t;
}

using families::lab_programme;

}  // namespace gmdem::testing
