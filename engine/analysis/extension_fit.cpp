#include "engine/analysis/extension_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include <nlopt.h>
#include <Eigen/Dense>
#include <boost/random/sobol.hpp>

#include "engine/analysis/number_text.hpp"

namespace gmdem::analysis {

using nlohmann::json;

namespace {

struct Evaluation {
    bool ok = false;
    double sse = std::numeric_limits<double>::infinity();
    double level = 1;
    Eigen::VectorXd r;  // weighted residuals, level applied
};

// The model's and the measurement's values at the objective's points, normalised by the measured peak.
struct Points {
    std::vector<double> model, measured, weight;
};

Points points_for(const FitSetup& s, const json& params, const std::vector<std::size_t>& tests,
                  const std::string& label) {
    Points p;
    const MeasuredDataset& d = *s.data;
    for (const std::size_t t : tests) {
        const MeasuredTest& m = d.tests[t];
        const ConditionGroup& g = d.groups[m.group];
        const SimulatedTest sim = s.simulator->simulate(d, g, params, label + " @ " + g.key);
        if (m.curve) {
            // A fixed set of points (the residual vector keeps its length); those ComparedPoints excludes at
            // this trial count as matched.
            const Curve c = thinned(*m.curve, s.curve_points);
            const ComparedPoints compared(sim.curve, sim.broke, *m.curve);
            const double w = 1.0 / static_cast<double>(c.size());
            for (std::size_t k = 0; k < c.size(); ++k) {
                const bool use = compared.at(c.x[k]);
                p.model.push_back(use ? sim.curve.at(c.x[k], sim.broke) / m.peak : 0.0);
                p.measured.push_back(use ? c.y[k] / m.peak : 0.0);
                p.weight.push_back(w);
            }
        } else {
            p.model.push_back(sim.peak() / m.peak);
            p.measured.push_back(1.0);
            p.weight.push_back(1.0);
        }
    }
    return p;
}

Evaluation score(const Points& p, bool fit_level) {
    Evaluation e;
    double sab = 0, saa = 0;
    for (std::size_t k = 0; k < p.model.size(); ++k) {
        sab += p.weight[k] * p.model[k] * p.measured[k];
        saa += p.weight[k] * p.model[k] * p.model[k];
    }
    e.level = fit_level && saa > 0 ? std::clamp(sab / saa, 0.5, 2.0) : 1.0;
    e.r.resize(static_cast<Eigen::Index>(p.model.size()));
    for (std::size_t k = 0; k < p.model.size(); ++k)
        e.r(static_cast<Eigen::Index>(k)) = std::sqrt(p.weight[k]) * (e.level * p.model[k] - p.measured[k]);
    e.sse = e.r.squaredNorm();
    e.ok = std::isfinite(e.sse);
    return e;
}

std::vector<AppliedExtension> with(const FitSetup& s, const std::vector<AppliedExtension>& extra) {
    std::vector<AppliedExtension> all = s.fixed;
    all.insert(all.end(), extra.begin(), extra.end());
    return all;
}

std::string values_label(const Extension& x, const std::vector<double>& v) {
    std::string out;
    for (const Effect e : effects_of(x)) out += (out.empty() ? "" : "+") + std::string(effect_name(e));
    for (std::size_t i = 0; i < v.size(); ++i) out += " " + x.parameters[i].name + "=" + num(v[i]);
    return out;
}

std::vector<double> unit_to_values(const Extension& x, const Eigen::VectorXd& u) {
    std::vector<double> v(x.parameters.size());
    for (std::size_t j = 0; j < v.size(); ++j) {
        const auto& p = x.parameters[j];
        v[j] = p.lo + std::clamp(u(static_cast<Eigen::Index>(j)), 0.0, 1.0) * (p.hi - p.lo);
    }
    return v;
}

// BOBYQA from u (the best start, scored as best), its first trust region initial_step wide in each unit
// range; leaves the best point seen in u and best, whether it converged, and why it stopped where that is
// worth a note.
void bobyqa_search(const FitSetup& s, double initial_step,
                   const std::function<Evaluation(const Eigen::VectorXd&)>& eval, Eigen::VectorXd& u,
                   Evaluation& best, bool& converged, std::vector<std::string>& notes) {
    const auto np = static_cast<unsigned>(u.size());
    const int budget = s.max_iterations * (static_cast<int>(np) + 2);
    // An unrunnable trial (unstable engine) scores well above anything seen, but finite: BOBYQA's quadratic
    // model cannot take an infinity.
    struct Context {
        const std::function<Evaluation(const Eigen::VectorXd&)>* eval;
        Eigen::VectorXd* u;
        Evaluation* best;
        double penalty;
    } ctx{&eval, &u, &best, 10.0 * std::max(best.sse, 1e-6)};
    const auto objective = [](unsigned n, const double* xv, double*, void* data) -> double {
        auto* c = static_cast<Context*>(data);
        const Eigen::VectorXd ux = Eigen::Map<const Eigen::VectorXd>(xv, static_cast<Eigen::Index>(n));
        const Evaluation e = (*c->eval)(ux);
        if (!e.ok) return c->penalty;
        if (e.sse < c->best->sse) {
            *c->best = e;
            *c->u = ux;
        }
        return e.sse;
    };
    const std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)> opt(nlopt_create(NLOPT_LN_BOBYQA, np),
                                                                     &nlopt_destroy);
    const std::vector<double> lo(np, 0.0), hi(np, 1.0);
    nlopt_set_lower_bounds(opt.get(), lo.data());
    nlopt_set_upper_bounds(opt.get(), hi.data());
    const std::vector<double> step(np, initial_step);
    nlopt_set_initial_step(opt.get(), step.data());
    nlopt_set_xtol_abs1(opt.get(), 5e-3);
    nlopt_set_ftol_rel(opt.get(), 1e-3);
    nlopt_set_maxeval(opt.get(), budget);
    nlopt_set_min_objective(opt.get(), objective, &ctx);
    std::vector<double> xv(u.data(), u.data() + u.size());
    double f = 0;
    const nlopt_result res = nlopt_optimize(opt.get(), xv.data(), &f);
    // ROUNDOFF_LIMITED: no smaller step can be told apart at the objective's own resolution.
    converged = res == NLOPT_XTOL_REACHED || res == NLOPT_FTOL_REACHED || res == NLOPT_SUCCESS ||
                res == NLOPT_ROUNDOFF_LIMITED;
    if (res == NLOPT_MAXEVAL_REACHED)
        notes.push_back("stopped at the evaluation budget (" + std::to_string(budget) + ")");
    else if (res < 0 && res != NLOPT_ROUNDOFF_LIMITED)
        notes.push_back(std::string("BOBYQA stopped: ") + nlopt_result_to_string(res));
}

// The result at u: values, level, standard errors (linearised, residual-scaled) and the information
// criterion change.
FitResult finished(const Extension& x, const std::vector<std::size_t>& fit_tests, const Eigen::VectorXd& u,
                   const Evaluation& cur, const Eigen::MatrixXd& J, int evaluations, FitResult r) {
    const std::size_t np = x.parameters.size();
    r.extension.values = unit_to_values(x, u);
    r.applied = split_values(x, r.extension.values);
    r.level = cur.level;
    r.objective = cur.sse;
    r.evaluations = evaluations;
    const double n = static_cast<double>(fit_tests.size());
    const double k = static_cast<double>(np) + 1.0;
    const double dof = std::max(1.0, n - k);
    const Eigen::MatrixXd A = J.transpose() * J;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
    r.sigma.assign(np, std::numeric_limits<double>::quiet_NaN());
    if (lu.rank() == static_cast<Eigen::Index>(np)) {
        const Eigen::MatrixXd cov = lu.inverse() * (cur.sse / dof);
        for (std::size_t j = 0; j < np; ++j) {
            const auto jj = static_cast<Eigen::Index>(j);
            r.sigma[j] = std::sqrt(std::max(0.0, cov(jj, jj))) * (x.parameters[j].hi - x.parameters[j].lo);
        }
    } else {
        r.notes.push_back("the fit does not determine every parameter (singular Jacobian): no uncertainty");
    }
    const double floor = 1e-12;
    r.aic_change = n * std::log(std::max(cur.sse, floor) / std::max(r.baseline_objective, floor)) + 2 * k;
    return r;
}

}  // namespace

std::vector<TestComparison> evaluate_model(const MeasuredDataset& d, TestSimulator& sim, const json& params,
                                           const std::vector<std::size_t>& tests, const std::string& label) {
    std::vector<TestSimulator::Request> wanted;
    for (const std::size_t t : tests) {
        const ConditionGroup& g = d.groups[d.tests[t].group];
        wanted.push_back({&g, params, label + " @ " + g.key});
    }
    sim.prefetch(d, wanted);
    std::vector<TestComparison> out;
    for (const std::size_t t : tests) {
        const MeasuredTest& m = d.tests[t];
        const ConditionGroup& g = d.groups[m.group];
        out.push_back(compare_test(m, t, sim.simulate(d, g, params, label + " @ " + g.key)));
    }
    return out;
}

json fitted_parameters(const FitSetup& s, const FitResult& r) {
    return apply_extensions(s.baseline, with(s, r.applied), s.context, r.level);
}

FitResult fit_extension(const FitSetup& s, const Extension& x, const std::vector<std::size_t>& fit_tests,
                        const std::vector<double>* start) {
    const std::size_t np = x.parameters.size();
    auto to_values = [&](const Eigen::VectorXd& u) { return unit_to_values(x, u); };
    int evaluations = 0;
    // The runs that evaluating each of these points needs, run at once where the simulator may
    // (TestSimulator::prefetch); eval() then finds them cached.
    auto prefetch = [&](const std::vector<Eigen::VectorXd>& points) {
        std::vector<TestSimulator::Request> wanted;
        for (const Eigen::VectorXd& u : points) {
            const std::vector<double> v = to_values(u);
            json params;
            try {
                params = apply_extensions(s.baseline, with(s, split_values(x, v)), s.context, 1.0);
            } catch (const std::exception&) {
                continue;  // eval() meets the same error and scores it
            }
            for (const std::size_t t : fit_tests) {
                const ConditionGroup& g = s.data->groups[s.data->tests[t].group];
                wanted.push_back({&g, params, "discrepancy fit: " + values_label(x, v) + " @ " + g.key});
            }
        }
        s.simulator->prefetch(*s.data, wanted);
    };
    auto eval = [&](const Eigen::VectorXd& u) {
        const std::vector<double> v = to_values(u);
        ++evaluations;
        try {
            const json params = apply_extensions(s.baseline, with(s, split_values(x, v)), s.context, 1.0);
            return score(points_for(s, params, fit_tests, "discrepancy fit: " + values_label(x, v)), true);
        } catch (const io::JobError&) {
            return Evaluation{};  // a trial the engine cannot run (unstable) counts as infinitely bad
        }
    };
    FitResult r;
    r.extension.effect = x.effect;
    Eigen::VectorXd u(static_cast<Eigen::Index>(np));
    for (std::size_t j = 0; j < np; ++j) {
        const auto& p = x.parameters[j];
        const double v0 = start && start->size() == np ? (*start)[j] : p.initial;
        u(static_cast<Eigen::Index>(j)) = std::clamp((v0 - p.lo) / (p.hi - p.lo), 0.0, 1.0);
    }
    {
        const json base = apply_extensions(s.baseline, s.fixed, s.context, 1.0);
        r.baseline_objective =
            score(points_for(s, base, fit_tests, "discrepancy: model without " + values_label(x, {})), false)
                .sse;
    }
    // The best of a list of points (the first if none runs), by objective.
    struct Best {
        Eigen::VectorXd u;
        Evaluation e;
        std::string name;
    };
    auto best_of = [&](const std::vector<Eigen::VectorXd>& points, const std::vector<std::string>& names) {
        prefetch(points);
        Best b{points[0], eval(points[0]), names[0]};
        for (std::size_t i = 1; i < points.size(); ++i) {
            const Evaluation e = eval(points[i]);
            if (e.ok && (!b.e.ok || e.sse < b.e.sse)) b = {points[i], e, names[i]};
        }
        return b;
    };
    // Without a given start, the best of the fixed starts (Extension::alternative_starts) is the local
    // search's, so a rugged objective (a bond that breaks or not within the range) is not searched from one
    // side only.
    std::vector<Eigen::VectorXd> starts = {u};
    std::vector<std::string> start_names = {"initial"};
    if (!start)
        for (const auto& alt : x.alternative_starts) {
            if (alt.size() != np) continue;
            Eigen::VectorXd ua(static_cast<Eigen::Index>(np));
            for (std::size_t j = 0; j < np; ++j) {
                const auto& p = x.parameters[j];
                ua(static_cast<Eigen::Index>(j)) = std::clamp((alt[j] - p.lo) / (p.hi - p.lo), 0.0, 1.0);
            }
            starts.push_back(ua);
            start_names.push_back("alternative " + std::to_string(start_names.size()));
        }
    Best first = best_of(starts, start_names);
    if (!first.e.ok)
        throw io::JobError(std::string("the ") + values_label(x, {}) +
                           " extension cannot run at its start point " + values_label(x, to_values(first.u)));

    const double h = 0.04;
    // Column j's forward step at u (backward at the upper bound).
    auto step_of = [&](const Eigen::VectorXd& u0, std::size_t j) {
        return u0(static_cast<Eigen::Index>(j)) + h <= 1.0 ? h : -h;
    };
    // J at u by forward differences, its columns' runs at once where the simulator may.
    auto jacobian = [&](const Eigen::VectorXd& u0, const Evaluation& e0) {
        std::vector<Eigen::VectorXd> columns;
        for (std::size_t j = 0; j < np; ++j) {
            Eigen::VectorXd uj = u0;
            uj(static_cast<Eigen::Index>(j)) += step_of(u0, j);
            columns.push_back(uj);
        }
        prefetch(columns);
        Eigen::MatrixXd J(e0.r.size(), static_cast<Eigen::Index>(np));
        for (std::size_t j = 0; j < np; ++j) {
            const Evaluation ej = eval(columns[j]);
            J.col(static_cast<Eigen::Index>(j)) =
                ej.ok ? Eigen::VectorXd((ej.r - e0.r) / step_of(u0, j)) : Eigen::VectorXd::Zero(e0.r.size());
        }
        return J;
    };
    struct Local {
        Eigen::VectorXd u;
        Evaluation cur;
        Eigen::MatrixXd J;
        bool converged = false;
        std::vector<std::string> notes;
        std::string start;
    };
    // BOBYQA from b, its first trust region initial_step wide (unit ranges).
    auto bobyqa_from = [&](const Best& b, double initial_step) {
        Local l{b.u, b.e, {}, false, {}, b.name};
        bobyqa_search(s, initial_step, eval, l.u, l.cur, l.converged, l.notes);
        l.J = jacobian(l.u, l.cur);  // for the standard errors
        return l;
    };
    // The local search from b: BOBYQA (a tenth of each range first; half that from a given start, as a
    // held-out fold starts at the full fit), or Levenberg-Marquardt for at most max_iterations steps.
    auto local_search = [&](const Best& b) {
        if (s.method == FitMethod::Bobyqa) return bobyqa_from(b, start != nullptr ? 0.05 : 0.1);
        Local l{b.u, b.e, {}, false, {}, b.name};
        double mu = 1e-2;
        for (int it = 0; it < s.max_iterations; ++it) {
            l.J = jacobian(l.u, l.cur);
            const Eigen::MatrixXd A = l.J.transpose() * l.J;
            const Eigen::VectorXd g = l.J.transpose() * l.cur.r;
            bool accepted = false;
            for (int tries = 0; tries < 3 && !accepted; ++tries) {
                Eigen::MatrixXd M = A;
                for (Eigen::Index k = 0; k < M.rows(); ++k) M(k, k) += mu * A(k, k) + 1e-9;
                const Eigen::VectorXd delta = M.ldlt().solve(-g);
                Eigen::VectorXd un = l.u + delta;
                for (Eigen::Index k = 0; k < un.size(); ++k) un(k) = std::clamp(un(k), 0.0, 1.0);
                if ((un - l.u).norm() < 2e-3) break;
                const Evaluation en = eval(un);
                if (en.ok && en.sse < l.cur.sse) {
                    const double gain = l.cur.sse - en.sse;
                    const double move = (un - l.u).norm();
                    l.u = un;
                    l.cur = en;
                    mu = std::max(1e-4, mu / 3);
                    accepted = true;
                    if (gain < 1e-3 * l.cur.sse || move < 5e-3) l.converged = true;
                } else {
                    mu *= 4;
                }
            }
            if (!accepted) {
                l.converged = true;  // no step lowers the objective: a local minimum at this resolution
                break;
            }
            if (l.converged) break;
        }
        if (!l.converged)
            l.notes.push_back("stopped at the iteration limit (" + std::to_string(s.max_iterations) + ")");
        return l;
    };
    Local best = local_search(first);
    // The global stage, where the local search stalled: a parameter still at its start (a DEM objective is
    // flat where no bond changes state, so a forward difference can read no slope). Sobol points fill the
    // box evenly at any count (Boost's sequence starts at its centre); the local search from the best of
    // them replaces the first one's result where it ends lower.
    const auto unmoved = [&](const Local& l, const Eigen::VectorXd& from) {
        for (Eigen::Index j = 0; j < l.u.size(); ++j)
            if (l.u(j) == from(j)) return true;
        return false;
    };
    const std::size_t global_points =
        np * static_cast<std::size_t>(std::max(0, s.global_points_per_parameter));
    if (!start && global_points > 0 && unmoved(best, first.u)) {
        std::vector<Eigen::VectorXd> points;
        std::vector<std::string> names;
        boost::random::sobol sobol(np);
        for (std::size_t i = 0; i < global_points; ++i) {
            Eigen::VectorXd ug(static_cast<Eigen::Index>(np));
            for (Eigen::Index j = 0; j < ug.size(); ++j) ug(j) = 0x1p-64 * static_cast<double>(sobol());
            points.push_back(ug);
            names.push_back("global " + std::to_string(i + 1));
        }
        const Best g = best_of(points, names);
        std::string why = "a parameter stayed at its start";
        if (g.e.ok) {
            Local l = local_search(g);
            // Stalled again: the differences at the Jacobian's step read no slope here either. BOBYQA's
            // quadratic model over a trust region as wide as the sample's spacing looks past that flatness.
            if (s.method == FitMethod::LevenbergMarquardt && unmoved(l, g.u)) {
                Local w = bobyqa_from(g, 1.0 / static_cast<double>(s.global_points_per_parameter));
                why += "; a second stall, searched with BOBYQA";
                if (w.cur.sse < l.cur.sse) l = std::move(w);
            }
            why += l.cur.sse < best.cur.sse ? "; its best point's local search ended lower"
                                            : "; it ended no lower";
            if (l.cur.sse < best.cur.sse) best = std::move(l);
        }
        r.notes.push_back("global stage (" + std::to_string(global_points) + " points): " + why);
    }
    r.start = best.start;
    r.converged = best.converged;
    r.notes.insert(r.notes.end(), best.notes.begin(), best.notes.end());
    return finished(x, fit_tests, best.u, best.cur, best.J, evaluations, std::move(r));
}

bool identifiable(const MeasuredDataset& d, Effect e, const std::vector<std::size_t>& tests) {
    std::map<std::string, std::set<double>> speeds, temps;
    std::set<std::string> dirs;
    bool curve = false, post = false;
    for (const std::size_t t : tests) {
        const MeasuredTest& m = d.tests[t];
        speeds[m.kind].insert(m.speed_mm_min);
        temps[m.kind].insert(m.temperature_C);
        if (!m.direction.empty()) dirs.insert(m.direction);
        if (m.curve) {
            curve = true;
            if (curve_features(*m.curve).post_peak_fraction >= 0) post = true;
        }
    }
    auto two = [](const std::map<std::string, std::set<double>>& m) {
        return std::any_of(m.begin(), m.end(), [](const auto& kv) { return kv.second.size() >= 2; });
    };
    switch (e) {
        case Effect::RateDependence:
            return two(speeds);
        case Effect::TemperatureDependence:
            return two(temps);
        case Effect::Anisotropy:
            return dirs.size() >= 2;
        case Effect::PreYieldNonlinearity:
            return curve;
        case Effect::PostYieldDuctility:
            return post;
    }
    return false;
}

namespace {
struct FoldSums {
    double sse_before = 0, sse_after = 0, noise_ss = 0;
    std::size_t tests = 0;
    int folds = 0;
    ChangeSums peak_change, curve_change;
};
void record(ChangeSums& sum, double before, double after, double noise) {
    ++sum.tests;
    sum.sse_before += before * before;
    sum.sse_after += after * after;
    sum.noise_ss += noise;
}
void add_to(ChangeSums& sum, const ChangeSums& c) {
    sum.tests += c.tests;
    sum.sse_before += c.sse_before;
    sum.sse_after += c.sse_after;
    sum.noise_ss += c.noise_ss;
}
FoldSums fold_sums(const MeasuredDataset& d, const std::vector<HeldOutFold>& folds,
                   const std::function<bool(const ConditionGroup&)>& where) {
    FoldSums s;
    for (const HeldOutFold& f : folds) {
        if (!where(d.groups[f.group])) continue;
        s.sse_before += f.sse_before;
        s.sse_after += f.sse_after;
        s.noise_ss += f.noise_ss;
        s.tests += f.tests;
        ++s.folds;
        add_to(s.peak_change, f.peak_change);
        add_to(s.curve_change, f.curve_change);
    }
    return s;
}
// One change error from the before and after folds' sums; not measured unless both count the same tests.
ChangeError change_error(const ChangeSums& before, bool before_refitted, const ChangeSums& after) {
    ChangeError e;
    if (after.tests == 0 || before.tests != after.tests) return e;
    e.tests = after.tests;
    const double n = static_cast<double>(after.tests);
    const auto rms = [n](double ss) { return std::sqrt(std::max(0.0, ss) / n); };
    const double sse_before = before_refitted ? before.sse_after : before.sse_before;
    e.before = rms(sse_before);
    e.after = rms(after.sse_after);
    e.before_beyond_noise = rms(sse_before - after.noise_ss);
    e.after_beyond_noise = rms(after.sse_after - after.noise_ss);
    e.noise = rms(after.noise_ss);
    return e;
}
}  // namespace

double heldout_rms(const MeasuredDataset& d, const std::vector<HeldOutFold>& folds,
                   const std::function<bool(const ConditionGroup&)>& where, bool after, int* count) {
    const FoldSums s = fold_sums(d, folds, where);
    if (count) *count = s.folds;
    return s.tests ? std::sqrt((after ? s.sse_after : s.sse_before) / static_cast<double>(s.tests)) : 0.0;
}

namespace {
double beyond_noise(const MeasuredDataset& d, const std::vector<HeldOutFold>& folds,
                    const std::function<bool(const ConditionGroup&)>& where, bool after) {
    const FoldSums s = fold_sums(d, folds, where);
    const double excess = (after ? s.sse_after : s.sse_before) - s.noise_ss;
    return s.tests && excess > 0 ? std::sqrt(excess / static_cast<double>(s.tests)) : 0.0;
}
}  // namespace

void summarise_heldout(HeldOut& h, const MeasuredDataset& d, const std::vector<HeldOutFold>& before_folds,
                       bool before_refitted, const std::vector<HeldOutFold>& after_folds,
                       const std::function<bool(const ConditionGroup&)>& acts) {
    const auto elsewhere = [&](const ConditionGroup& g) { return !acts(g); };
    h.before = heldout_rms(d, before_folds, acts, before_refitted, &h.folds);
    h.after = heldout_rms(d, after_folds, acts, true);
    h.other_before = heldout_rms(d, before_folds, elsewhere, before_refitted, &h.other_folds);
    h.other_after = heldout_rms(d, after_folds, elsewhere, true);
    h.before_beyond_noise = beyond_noise(d, before_folds, acts, before_refitted);
    h.after_beyond_noise = beyond_noise(d, after_folds, acts, true);
    const FoldSums s = fold_sums(d, after_folds, acts);
    h.noise = s.tests ? std::sqrt(s.noise_ss / static_cast<double>(s.tests)) : 0.0;
    const FoldSums p = fold_sums(d, before_folds, acts);
    h.peak_change = change_error(p.peak_change, before_refitted, s.peak_change);
    h.curve_change = change_error(p.curve_change, before_refitted, s.curve_change);
}

bool acts_on(Effect e, const ConditionGroup& g, const ConditionGroup& ref) {
    switch (e) {
        case Effect::RateDependence:
            return g.speed_mm_min != ref.speed_mm_min;
        case Effect::TemperatureDependence:
            return g.temperature_C != ref.temperature_C;
        case Effect::Anisotropy:
            return g.direction != ref.direction;
        default:
            return true;
    }
}

std::vector<std::size_t> peak_anchor_tests(const MeasuredDataset& d, const std::string& kind,
                                           std::size_t held_group) {
    const ConditionGroup& ref = d.groups[d.reference_group];
    if (ref.kind == kind) return ref.tests;
    std::size_t best = d.groups.size();
    for (std::size_t g = 0; g < d.groups.size(); ++g)
        if (g != held_group && d.groups[g].kind == kind &&
            (best == d.groups.size() || d.groups[g].tests.size() > d.groups[best].tests.size()))
            best = g;
    return best == d.groups.size() ? std::vector<std::size_t>{} : d.groups[best].tests;
}

HeldOut leave_one_condition_out(const FitSetup& s, const Extension& x, const FitResult& full,
                                const std::vector<TestComparison>& baseline_cmp,
                                const std::vector<Effect>& design) {
    HeldOut h;
    const MeasuredDataset& d = *s.data;
    const ConditionGroup& ref = d.groups[d.reference_group];
    const std::vector<Effect> effects = effects_of(x);
    const std::vector<Effect>& cut_by = design.empty() ? effects : design;
    auto relevant = [&](const ConditionGroup& g) {
        return std::any_of(effects.begin(), effects.end(), [&](Effect e) { return acts_on(e, g, ref); });
    };
    FitSetup fold_setup = s;
    fold_setup.max_iterations = std::min(s.max_iterations, 3);
    const bool condition =
        std::any_of(effects.begin(), effects.end(), [](Effect e) { return !is_curve_shape(e); });
    // Fits the extension without `held`, predicts `held` and adds its errors to the sums.
    auto fold = [&](const std::string& label, std::size_t group, const std::vector<std::size_t>& held) {
        const bool counts = relevant(d.groups[group]);
        std::vector<std::size_t> fit;
        for (std::size_t t = 0; t < d.tests.size(); ++t)
            if (std::find(held.begin(), held.end(), t) == held.end()) fit.push_back(t);
        const FitResult r = fit_extension(fold_setup, x, fit, &full.extension.values);
        const json params = fitted_parameters(fold_setup, r);
        // The anchors of the held-out tests' kinds, run with them (one batch of runs).
        std::map<std::string, std::vector<std::size_t>> anchors;
        std::vector<std::size_t> wanted = held;
        if (condition)
            for (const std::size_t t : held) {
                const std::string& kind = d.tests[t].kind;
                if (anchors.count(kind)) continue;
                std::vector<std::size_t> a = peak_anchor_tests(d, kind, group);
                std::erase_if(
                    a, [&](std::size_t i) { return std::find(held.begin(), held.end(), i) != held.end(); });
                wanted.insert(wanted.end(), a.begin(), a.end());
                anchors[kind] = std::move(a);
            }
        const auto run = evaluate_model(d, *s.simulator, params, wanted,
                                        "discrepancy held-out " + values_label(x, r.extension.values));
        std::map<std::size_t, const TestComparison*> by_test;
        for (const auto& c : run) by_test[c.test] = &c;
        const auto anchor_mean = [&](const std::vector<std::size_t>& a, bool refitted) {
            double m = 0;
            for (const std::size_t t : a)
                m += refitted ? by_test[t]->peak_log_ratio : baseline_cmp[t].peak_log_ratio;
            return m / static_cast<double>(a.size());
        };
        const auto anchor_comparisons = [&](const std::vector<std::size_t>& a, bool refitted) {
            std::vector<const TestComparison*> out;
            for (const std::size_t t : a) out.push_back(refitted ? by_test[t] : &baseline_cmp[t]);
            return out;
        };
        HeldOutFold f{label, group, held.size(), 0, 0, 0, {}, {}};
        for (const std::size_t t : held) {
            const TestComparison& c = *by_test[t];
            const double b = baseline_cmp[t].error;
            f.sse_before += b * b;
            f.sse_after += c.error * c.error;
            const double noise = t < s.noise_variance.size() ? s.noise_variance[t] : 0.0;
            f.noise_ss += noise;
            const auto a = anchors.find(d.tests[t].kind);
            if (a == anchors.end() || a->second.empty()) continue;
            const double anchor_share = 1.0 + 1.0 / static_cast<double>(a->second.size());
            const double pb = baseline_cmp[t].peak_log_ratio - anchor_mean(a->second, false);
            const double pa = c.peak_log_ratio - anchor_mean(a->second, true);
            record(f.peak_change, pb, pa, s.peak_noise_variance * anchor_share);
            const double cb = curve_change_error(baseline_cmp[t], anchor_comparisons(a->second, false));
            const double ca = curve_change_error(c, anchor_comparisons(a->second, true));
            if (cb < 0 || ca < 0) continue;
            record(f.curve_change, cb, ca, noise * anchor_share);
        }
        h.fold_list.push_back(f);
        const double k = static_cast<double>(held.size());
        json detail = {{"held_out", label},
                       {"relevant", counts},
                       {"tests", held.size()},
                       {"error_before", std::sqrt(f.sse_before / k)},
                       {"error_after", std::sqrt(f.sse_after / k)},
                       {"values", r.extension.values},
                       {"level", r.level}};
        for (const auto& [name, c] : {std::pair{"peak_change_error", &f.peak_change},
                                      std::pair{"curve_change_error", &f.curve_change}})
            if (c->tests > 0) {
                const double kc = static_cast<double>(c->tests);
                detail[std::string(name) + "_before"] = std::sqrt(c->sse_before / kc);
                detail[std::string(name) + "_after"] = std::sqrt(c->sse_after / kc);
            }
        h.detail.push_back(detail);
    };
    for (std::size_t g = 0; g < d.groups.size(); ++g) {
        if (g == d.reference_group) continue;
        std::vector<std::size_t> rest;
        for (std::size_t t = 0; t < d.tests.size(); ++t)
            if (d.tests[t].group != g) rest.push_back(t);
        if (std::all_of(cut_by.begin(), cut_by.end(), [&](Effect e) { return identifiable(d, e, rest); })) {
            fold(d.groups[g].key, g, d.groups[g].tests);
            continue;
        }
        // The only condition that shows the effect (one XMD condition, say): holding it out would test the
        // extension where it cannot matter. Its replicates are held out one at a time instead, so the effect
        // is still judged on tests it was not fitted to.
        const auto& tests = d.groups[g].tests;
        if (tests.size() < 2) {
            ++h.skipped;
            h.detail.push_back(
                {{"held_out", d.groups[g].key},
                 {"skipped", "the effect cannot be identified without it, and it has one test"}});
            continue;
        }
        for (std::size_t t : tests) fold(d.groups[g].key + " replicate " + d.tests[t].id, g, {t});
    }
    summarise_heldout(h, d, h.fold_list, false, h.fold_list, relevant);
    return h;
}

}  // namespace gmdem::analysis
