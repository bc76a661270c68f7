#include "engine/analysis/discrepancy_diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <Eigen/Dense>
#include <boost/math/distributions/students_t.hpp>

namespace gmdem::analysis {

using nlohmann::json;

namespace {

std::string num(double v, const char* f = "%.3g") {
    char buf[48];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

struct MeanT {
    double mean = 0, sd = 0, t = 0;
    std::size_t n = 0;
};

// Mean of v with its t statistic; the spread is at least floor_sd (the replicate scatter of one value).
MeanT mean_t(const std::vector<double>& v, double floor_sd) {
    MeanT r;
    r.n = v.size();
    if (v.empty()) return r;
    for (double x : v) r.mean += x;
    r.mean /= static_cast<double>(v.size());
    double ss = 0;
    for (double x : v) ss += (x - r.mean) * (x - r.mean);
    r.sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
    const double sd = std::max(r.sd, floor_sd);
    r.t = sd > 0 ? r.mean * std::sqrt(static_cast<double>(v.size())) / sd : 0.0;
    return r;
}

// True when some kind's tests take at least two values of the condition.
template <class F>
bool varies_within_a_kind(const MeasuredDataset& d, F value) {
    std::map<std::string, std::set<double>> seen;
    for (const auto& t : d.tests) seen[t.kind].insert(value(t));
    return std::any_of(seen.begin(), seen.end(), [](const auto& kv) { return kv.second.size() >= 2; });
}

// The |t| a condition effect needs: Student's t quantile at 1 - alpha / 2 for dof degrees of freedom.
double t_needed(double alpha, int dof) {
    if (dof < 1) return std::numeric_limits<double>::infinity();
    return boost::math::quantile(boost::math::complement(boost::math::students_t(dof), alpha / 2));
}

struct ConditionFit {
    bool rate = false, temperature = false, direction = false;
    double b_rate = 0, t_rate = 0, span_rate = 0;  // per decade of speed (ln units), range in decades
    double b_temp = 0, t_temp = 0, span_temp = 0;  // per C, range in C
    double b_dir = 0, t_dir = 0;                   // XMD - MD (ln units)
    double residual_sd = 0;
    int dof = 0;
};

ConditionFit fit_conditions(const MeasuredDataset& d, const std::vector<TestComparison>& cmp,
                            const NoiseFloor& noise) {
    ConditionFit f;
    f.rate = varies_within_a_kind(d, [](const MeasuredTest& t) { return std::log10(t.speed_mm_min); });
    f.temperature = varies_within_a_kind(d, [](const MeasuredTest& t) { return t.temperature_C; });
    f.direction =
        varies_within_a_kind(d, [](const MeasuredTest& t) { return t.direction == "XMD" ? 1.0 : 0.0; }) &&
        std::any_of(d.tests.begin(), d.tests.end(),
                    [](const MeasuredTest& t) { return t.direction == "MD"; });
    std::vector<std::string> kinds;
    for (const auto& t : d.tests)
        if (std::find(kinds.begin(), kinds.end(), t.kind) == kinds.end()) kinds.push_back(t.kind);
    const int p = static_cast<int>(kinds.size()) + f.rate + f.temperature + f.direction;
    const int n = static_cast<int>(cmp.size());
    if (n <= p || (!f.rate && !f.temperature && !f.direction)) {
        f.rate = f.temperature = f.direction = false;  // nothing to fit, or too few tests for the terms
        return f;
    }
    Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, p);
    Eigen::VectorXd y(n);
    double smin = 1e300, smax = -1e300, tmin = 1e300, tmax = -1e300;
    for (int i = 0; i < n; ++i) {
        const MeasuredTest& t = d.tests[cmp[static_cast<std::size_t>(i)].test];
        int c = 0;
        for (const auto& k : kinds) X(i, c++) = t.kind == k ? 1.0 : 0.0;
        if (f.rate) X(i, c++) = std::log10(t.speed_mm_min);
        if (f.temperature) X(i, c++) = t.temperature_C;
        if (f.direction) X(i, c++) = t.direction == "XMD" ? 1.0 : 0.0;
        y(i) = cmp[static_cast<std::size_t>(i)].peak_log_ratio;
        smin = std::min(smin, std::log10(t.speed_mm_min));
        smax = std::max(smax, std::log10(t.speed_mm_min));
        tmin = std::min(tmin, t.temperature_C);
        tmax = std::max(tmax, t.temperature_C);
    }
    const Eigen::MatrixXd XtX = X.transpose() * X;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(XtX);
    if (lu.rank() < p) {  // the conditions are confounded (e.g. speed varies only with temperature)
        f.rate = f.temperature = f.direction = false;
        return f;
    }
    const Eigen::VectorXd b = lu.solve(X.transpose() * y);
    const Eigen::MatrixXd inv = lu.inverse();
    const double rss = (y - X * b).squaredNorm();
    f.dof = n - p;
    f.residual_sd = std::sqrt(rss / f.dof);
    // Without replicates the floor is an assumption, not a measurement: the residuals' own spread decides,
    // with the t quantile for their few degrees of freedom.
    const double s = noise.assumed ? f.residual_sd : std::max(f.residual_sd, noise.peak_log_sd);
    int c = static_cast<int>(kinds.size());
    if (f.rate) {
        f.b_rate = b(c);
        f.t_rate = b(c) / (s * std::sqrt(inv(c, c)));
        f.span_rate = smax - smin;
        ++c;
    }
    if (f.temperature) {
        f.b_temp = b(c);
        f.t_temp = b(c) / (s * std::sqrt(inv(c, c)));
        f.span_temp = tmax - tmin;
        ++c;
    }
    if (f.direction) {
        f.b_dir = b(c);
        f.t_dir = b(c) / (s * std::sqrt(inv(c, c)));
    }
    return f;
}

}  // namespace

Diagnosis diagnose(const MeasuredDataset& d, const std::vector<TestComparison>& cmp, const NoiseFloor& noise,
                   const DiagnosisOptions& o, const std::set<Effect>& allowed) {
    Diagnosis out;
    out.tested = json::array();
    auto consider = [&](Effect e, bool assessable, double t, double size, double hint, json evidence,
                        bool large, const std::string& why, double needed, json interval = nullptr) {
        json row = {{"effect", effect_name(e)}, {"assessable", assessable}};
        if (assessable) {
            row["t"] = t;
            row["t_needed"] = needed;
            row["size"] = size;
        }
        const bool significant = assessable && std::abs(t) >= needed && large;
        row["found"] = significant && allowed.count(e) > 0;
        row["why"] = why;
        if (significant && !allowed.count(e)) row["why"] = why + " (not among the effects this job may try)";
        if (assessable && !interval.is_null()) row["size_interval_95"] = interval;
        out.tested.push_back(row);
        if (significant && allowed.count(e))
            out.candidates.push_back({e, t, size, hint, std::move(evidence)});
    };

    const ConditionFit cf = fit_conditions(d, cmp, noise);
    const double cond_needed =
        t_needed(noise.assumed ? o.false_alarm_rate_without_replicates : o.false_alarm_rate, cf.dof);
    // A condition term's 95 % interval, from its estimate b (ln units) and t, in the size's units.
    auto interval = [&](double b, double t, auto to_size) -> json {
        if (t == 0 || cf.dof < 1) return nullptr;
        const double half = t_needed(0.05, cf.dof) * std::abs(b / t);
        return json::array({to_size(b - half), to_size(b + half)});
    };
    const auto per_decade = [](double b) { return b / std::log(10.0); };
    const auto same = [](double b) { return b; };
    const auto ratio_of = [](double b) { return std::exp(b); };
    const std::string sd_note = "residual sd " + num(cf.residual_sd) +
                                (noise.assumed ? " (no replicates: the residuals' spread is the noise)"
                                               : ", replicate sd " + num(noise.peak_log_sd)) +
                                "; |t| >= " + num(cond_needed) + " needed";
    {
        const double total = std::abs(cf.b_rate) * cf.span_rate;
        const double pct = 100 * (std::exp(cf.b_rate) - 1);
        consider(Effect::RateDependence, cf.rate, cf.t_rate, cf.b_rate / std::log(10.0),
                 cf.b_rate / std::log(10.0),
                 {{"peak_change_percent_per_decade_of_speed", pct},
                  {"t", cf.t_rate},
                  {"speed_range_decades", cf.span_rate},
                  {"speeds_mm_min", d.distinct_speeds()},
                  {"implied_rate_exponent", cf.b_rate / std::log(10.0)}},
                 total > o.min_condition_effect,
                 cf.rate
                     ? "measured/model peak changes " + num(pct) +
                           " % per decade of speed (t = " + num(cf.t_rate) + ", " + sd_note + ")"
                     : "the speed does not vary within a test kind (or is confounded with another condition)",
                 cond_needed, interval(cf.b_rate, cf.t_rate, per_decade));
    }
    {
        const double total = std::abs(cf.b_temp) * cf.span_temp;
        consider(Effect::TemperatureDependence, cf.temperature, cf.t_temp, cf.b_temp, cf.b_temp,
                 {{"peak_change_percent_per_C", 100 * cf.b_temp},
                  {"t", cf.t_temp},
                  {"temperature_range_C", cf.span_temp},
                  {"temperatures_C", d.distinct_temperatures()}},
                 total > o.min_condition_effect,
                 cf.temperature ? "measured/model peak changes " + num(100 * cf.b_temp) +
                                      " % per C (t = " + num(cf.t_temp) + ", " + sd_note + ")"
                                : "the temperature does not vary within a test kind (or is confounded)",
                 cond_needed, interval(cf.b_temp, cf.t_temp, same));
    }
    {
        const double ratio = std::exp(cf.b_dir);
        // The extension's start: a with (1 - a) / (1 + a) = the ratio (model_extension.cpp).
        consider(Effect::Anisotropy, cf.direction, cf.t_dir, ratio, std::tanh(-0.5 * cf.b_dir),
                 {{"xmd_to_md_peak_ratio", ratio}, {"t", cf.t_dir}},
                 std::abs(cf.b_dir) > o.min_condition_effect,
                 cf.direction ? "measured/model peak XMD/MD ratio " + num(ratio) + " (t = " + num(cf.t_dir) +
                                    ", " + sd_note + ")"
                              : "the tests do not cover both MD and XMD within a test kind",
                 cond_needed, interval(cf.b_dir, cf.t_dir, ratio_of));
    }
    std::vector<double> shape, post;
    for (const auto& c : cmp) {
        if (c.has_curve && c.shape_log_ratio != 0) shape.push_back(c.shape_log_ratio);
        if (c.has_curve && c.has_post_peak) post.push_back(c.post_peak_excess);
    }
    {
        const MeanT m = mean_t(shape, noise.shape_log_sd);
        const double ratio = std::exp(m.mean);
        consider(Effect::PreYieldNonlinearity, m.n >= 2, m.t, ratio, ratio,
                 {{"initial_slope_over_secant_measured_to_model", ratio}, {"t", m.t}, {"tests", m.n}},
                 m.mean > std::log(o.min_shape_ratio),
                 m.n >= 2
                     ? "the measured initial slope / secant to peak is " + num(ratio) +
                           " x the model's (t = " + num(m.t) + " over " + std::to_string(m.n) + " curves)"
                     : "fewer than 2 measured curves: the pre-yield shape cannot be compared",
                 o.t_critical);
    }
    {
        const MeanT m = mean_t(post, noise.post_peak_sd);
        double measured_level = 0;
        std::size_t k = 0;
        for (const auto& c : cmp)
            if (c.has_curve && c.has_post_peak) {
                measured_level += curve_features(*d.tests[c.test].curve).post_peak_fraction;
                ++k;
            }
        measured_level = k ? measured_level / static_cast<double>(k) : 0.0;
        consider(Effect::PostYieldDuctility, m.n >= 2, m.t, m.mean, measured_level,
                 {{"post_peak_force_excess_fraction_of_peak", m.mean},
                  {"measured_post_peak_fraction_of_peak", measured_level},
                  {"t", m.t},
                  {"tests", m.n}},
                 m.mean > o.min_post_peak_excess,
                 m.n >= 2
                     ? "after its peak the measurement carries " + num(m.mean) +
                           " x peak more force on average than the model (t = " + num(m.t) + ")"
                     : "fewer than 2 measured curves reach past their peak: ductility cannot be compared",
                 o.t_critical);
    }
    std::sort(out.candidates.begin(), out.candidates.end(),
              [](const Candidate& a, const Candidate& b) { return std::abs(a.t) > std::abs(b.t); });
    return out;
}

json unexplained_structure(const MeasuredDataset& d, const std::vector<TestComparison>& cmp,
                           const NoiseFloor& noise, const DiagnosisOptions& o) {
    json out = json::array();
    const double region_floor = std::max(o.min_region_residual, 3 * noise.curve_nrmse);
    for (std::size_t r = 0; r < 3; ++r) {
        std::vector<double> v, lo_x, hi_x;
        for (const auto& c : cmp) {
            if (!c.has_curve) continue;
            const MeasuredTest& m = d.tests[c.test];
            if (r == 2 && !c.has_post_peak) continue;
            v.push_back(c.region_residual[r]);
            lo_x.push_back(kRegions[r].lo * m.x_at_peak);
            hi_x.push_back(std::min(kRegions[r].hi * m.x_at_peak, m.curve->x_end()));
        }
        if (v.size() < 2) continue;
        const MeanT m = mean_t(v, noise.curve_nrmse);
        if (std::abs(m.mean) < region_floor || std::abs(m.t) < o.t_critical) continue;
        std::sort(lo_x.begin(), lo_x.end());
        std::sort(hi_x.begin(), hi_x.end());
        out.push_back(
            {{"where",
              {{"region", kRegions[r].name},
               {"from", lo_x[lo_x.size() / 2]},
               {"to", hi_x[hi_x.size() / 2]},
               {"axis", "strain or displacement_mm (median over the tests)"}}},
             {"evidence", {{"mean_residual_fraction_of_peak", m.mean}, {"t", m.t}, {"tests", m.n}}},
             {"note",
              std::string("the model is ") + (m.mean > 0 ? "above" : "below") + " the measurements by " +
                  num(100 * std::abs(m.mean)) +
                  " % of the peak on average in this region, after every candidate effect was tried"}});
    }
    std::map<std::string, std::vector<double>> by_kind;
    for (const auto& c : cmp) by_kind[d.tests[c.test].kind].push_back(c.peak_log_ratio);
    for (const auto& [kind, v] : by_kind) {
        const MeanT m = mean_t(v, noise.peak_log_sd);
        const bool large = std::abs(m.mean) >= std::max(o.min_kind_offset, 3 * noise.peak_log_sd);
        if (!large || std::abs(m.t) < o.t_critical) continue;
        const double model_over_measured = std::exp(-m.mean);
        out.push_back(
            {{"where", {{"kind", kind}, {"metric", "peak"}}},
             {"evidence",
              {{"model_to_measured_peak_ratio", model_over_measured}, {"t", m.t}, {"tests", m.n}}},
             {"note",
              "the model's " + kind + " peak is " + num(model_over_measured) +
                  " x the measured one on average; no effect of the vocabulary maps to an offset of "
                  "one test kind" +
                  (noise.assumed ? " (the noise floor is assumed, not measured: weak evidence)" : "")}});
    }
    return out;
}

json data_support(const MeasuredDataset& d, const NoiseFloor& noise) {
    json s = json::array();
    std::size_t curves = 0;
    for (const auto& t : d.tests) curves += t.curve ? 1 : 0;
    s.push_back(std::to_string(d.tests.size()) + " tests in " + std::to_string(d.groups.size()) +
                " conditions, " + std::to_string(curves) + " with a measured curve.");
    if (noise.assumed)
        s.push_back(
            "No replicates: the scatter of a test is not measured. A condition effect is judged against the "
            "residual scatter of the fit over the conditions (few degrees of freedom: only a strong trend is "
            "named); curve-shape patterns against an assumed scatter.");
    if (curves < 2)
        s.push_back(
            "Summary values only: the curve shape (pre_yield_nonlinearity, post_yield_ductility) cannot be "
            "assessed; a linear-to-brittle model matches any single peak and strain at peak by "
            "construction.");
    if (!varies_within_a_kind(d, [](const MeasuredTest& t) { return std::log10(t.speed_mm_min); }))
        s.push_back(
            "One speed per test kind: rate_dependence cannot be separated from the difference between "
            "kinds.");
    if (!varies_within_a_kind(d, [](const MeasuredTest& t) { return t.temperature_C; }))
        s.push_back("One temperature: temperature_dependence cannot be assessed.");
    if (d.distinct_directions().size() < 2 ||
        std::none_of(d.tests.begin(), d.tests.end(),
                     [](const MeasuredTest& t) { return t.direction == "XMD"; }))
        s.push_back("Directions not both given (MD and XMD): anisotropy cannot be assessed.");
    return s;
}

}  // namespace gmdem::analysis
