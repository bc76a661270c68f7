#include "engine/analysis/test_comparison.hpp"

#include <cmath>

namespace gmdem::analysis {

using nlohmann::json;

namespace {

double shape_ratio(const CurveFeatures& f) {
    return f.secant_slope > 0 && f.initial_slope > 0 ? f.initial_slope / f.secant_slope : 0.0;
}

}  // namespace

TestComparison compare_test(const MeasuredTest& m, std::size_t index, const SimulatedTest& sim) {
    TestComparison c;
    c.test = index;
    const CurveFeatures fs = curve_features(sim.curve);
    c.peak_log_ratio = fs.peak > 0 ? std::log(m.peak / fs.peak) : 0.0;
    if (m.x_at_peak > 0 && fs.x_at_peak > 0) c.x_peak_log_ratio = std::log(m.x_at_peak / fs.x_at_peak);
    c.error = std::abs(c.peak_log_ratio);
    if (!m.curve) return c;
    c.has_curve = true;
    const Curve& mc = *m.curve;
    const CurveFeatures fm = curve_features(mc);
    c.nrmse = normalised_rmse(sim.curve, mc, sim.broke);
    c.error = c.nrmse;
    const double rm = shape_ratio(fm), rs = shape_ratio(fs);
    if (rm > 0 && rs > 0) c.shape_log_ratio = std::log(rm / rs);
    if (fm.post_peak_fraction >= 0) {
        c.has_post_peak = true;
        c.post_peak_excess = fm.post_peak_fraction - post_peak_fraction_on(sim.curve, mc, sim.broke);
    }
    for (std::size_t r = 0; r < 3; ++r)
        c.region_residual[r] = mean_residual(sim.curve, mc, sim.broke, kRegions[r].lo, kRegions[r].hi);
    c.residual = residual_curve(sim.curve, mc, sim.broke);
    return c;
}

double curve_change_error(const TestComparison& held, const std::vector<const TestComparison*>& anchors) {
    std::vector<const Curve*> with_curve;
    for (const TestComparison* a : anchors)
        if (a->residual.size() >= 2) with_curve.push_back(&a->residual);
    if (held.residual.size() == 0 || with_curve.empty()) return -1.0;
    double ss = 0;
    for (std::size_t i = 0; i < held.residual.size(); ++i) {
        const double x = held.residual.x[i];
        double sum = 0;
        int n = 0;
        for (const Curve* a : with_curve)
            if (x >= a->x.front() && x <= a->x.back()) {
                sum += a->at(x, false);
                ++n;
            }
        const double d = held.residual.y[i] - (n ? sum / n : 0.0);
        ss += d * d;
    }
    return std::sqrt(ss / static_cast<double>(held.residual.size()));
}

json comparison_json(const TestComparison& c, const MeasuredTest& m) {
    json j = {{"test", m.id}, {"error", c.error}, {"peak_error", std::exp(-c.peak_log_ratio) - 1.0}};
    if (c.x_peak_log_ratio != 0) j["x_at_peak_error"] = std::exp(-c.x_peak_log_ratio) - 1.0;
    if (c.has_curve) {
        j["nrmse"] = c.nrmse;
        j["initial_slope_shape_error"] = std::exp(-c.shape_log_ratio) - 1.0;
        if (c.has_post_peak) j["post_peak_force_error"] = -c.post_peak_excess;
        json regions = json::object();
        for (std::size_t r = 0; r < 3; ++r) regions[kRegions[r].name] = c.region_residual[r];
        j["mean_residual_by_region"] = regions;
    }
    return j;
}

NoiseFloor noise_floor(const MeasuredDataset& d) {
    NoiseFloor n;
    double ss_peak = 0, ss_shape = 0, ss_post = 0, ss_curve = 0;
    int dof = 0, dof_shape = 0, dof_post = 0, n_curves = 0;
    for (const auto& g : d.groups) {
        const std::size_t k = g.tests.size();
        if (k < 2) continue;
        std::vector<double> lp, ls, pp;
        std::vector<const Curve*> curves;
        for (const std::size_t t : g.tests) {
            const MeasuredTest& m = d.tests[t];
            lp.push_back(std::log(m.peak));
            if (m.curve) {
                const CurveFeatures f = curve_features(*m.curve);
                if (f.secant_slope > 0 && f.initial_slope > 0)
                    ls.push_back(std::log(f.initial_slope / f.secant_slope));
                if (f.post_peak_fraction >= 0) pp.push_back(f.post_peak_fraction);
                curves.push_back(&*m.curve);
            }
        }
        auto add = [](const std::vector<double>& v, double& ss, int& df) {
            if (v.size() < 2) return;
            double mean = 0;
            for (double x : v) mean += x;
            mean /= static_cast<double>(v.size());
            for (double x : v) ss += (x - mean) * (x - mean);
            df += static_cast<int>(v.size()) - 1;
        };
        add(lp, ss_peak, dof);
        add(ls, ss_shape, dof_shape);
        add(pp, ss_post, dof_post);
        if (curves.size() >= 2) {
            // Pairwise: each replicate against each other one, on its compared points (the same measure as a
            // test's nRMSE). A difference of two replicates carries the scatter twice: halve the mean square.
            // Beyond the end of a record that stops unbroken its force is unknown, not zero: it holds its
            // last value, else a few points of a longer record would count as the whole peak.
            for (std::size_t i = 0; i < curves.size(); ++i)
                for (std::size_t j = 0; j < curves.size(); ++j)
                    if (i != j) {
                        const bool broke = loaded_end(*curves[j]) < curves[j]->size();
                        const double e = normalised_rmse(*curves[j], *curves[i], broke);
                        ss_curve += 0.5 * e * e / static_cast<double>(curves.size() - 1);
                    }
            n_curves += static_cast<int>(curves.size());
        }
    }
    n.dof = dof;
    if (dof == 0) {
        n.assumed = true;
        return n;
    }
    n.peak_log_sd = std::sqrt(ss_peak / dof);
    if (dof_shape > 0) n.shape_log_sd = std::sqrt(ss_shape / dof_shape);
    if (dof_post > 0) n.post_peak_sd = std::sqrt(ss_post / dof_post);
    if (n_curves > 0) {
        n.curve_nrmse = std::sqrt(ss_curve / n_curves);
        n.curve_measured = true;
    }
    return n;
}

double error_noise_variance(const MeasuredTest& m, const NoiseFloor& n) {
    if (!m.curve) return n.assumed ? 0.0 : n.peak_log_sd * n.peak_log_sd;
    if (n.curve_measured) return n.curve_nrmse * n.curve_nrmse;
    const double p = point_noise(*m.curve);
    return p * p;
}

json noise_json(const NoiseFloor& n) {
    json j = {{"replicate_degrees_of_freedom", n.dof},
              {"peak_relative_sd", n.peak_log_sd},
              {"initial_slope_shape_relative_sd", n.shape_log_sd},
              {"post_peak_force_sd", n.post_peak_sd},
              {"curve_nrmse", n.curve_nrmse}};
    j["source"] =
        n.assumed ? "assumed: the dataset has no replicates (tests with identical conditions), so the noise "
                    "floor is not measured; these are typical index-test scatters"
                  : "pooled scatter of the replicates about their condition means";
    return j;
}

}  // namespace gmdem::analysis
