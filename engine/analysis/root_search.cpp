#include "engine/analysis/root_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "engine/analysis/number_text.hpp"

namespace gmdem::analysis {

namespace {

std::string pct(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%+.3g %%", 100.0 * v);
    return buf;
}

}  // namespace

RootSearchResult root_search(const std::function<double(double)>& evaluate, double start_parameter,
                             std::optional<double> start_response, const RootSearchOptions& o) {
    RootSearchResult res;
    res.exponent = o.prior_exponent;
    const double target = o.target;
    if (!(target > 0) || !std::isfinite(target)) {
        res.reason = "the target " + num(target) + " is not a positive number";
        return res;
    }
    if (!(start_parameter > 0) || !std::isfinite(start_parameter)) {
        res.reason = "the start value " + num(start_parameter) + " is not a positive number";
        return res;
    }
    auto add = [&](double p, double r, const char* step) {
        RootSearchPoint pt{p, r, r / target - 1.0, step};
        res.points.push_back(pt);
        if (res.points.size() == 1 || std::abs(pt.relative_error) < std::abs(res.best.relative_error))
            res.best = pt;
        return pt;
    };
    auto bad_response = [&](const RootSearchPoint& pt) {
        if (pt.response > 0 && std::isfinite(pt.response)) return false;
        res.reason =
            "the response at " + num(pt.parameter) + " is " + num(pt.response) + ", not a positive number";
        return true;
    };
    auto done = [&](const RootSearchPoint& pt) {
        return std::abs(pt.relative_error) <= o.relative_tolerance;
    };

    double r0 = 0;
    if (start_response) {
        r0 = *start_response;
    } else {
        if (o.max_evaluations < 1) {
            res.reason = "no evaluation allowed";
            return res;
        }
        r0 = evaluate(start_parameter);
        ++res.evaluations;
    }
    const RootSearchPoint first = add(start_parameter, r0, "start");
    if (bad_response(first)) return res;
    if (done(first)) {
        res.converged = true;
        return res;
    }

    double b = std::clamp(o.prior_exponent, o.min_exponent, o.max_exponent);
    bool force_bisection = false;
    int slow_steps = 0;
    // A trial the run cannot answer (no positive response: a dynamic run whose weak bonds break at once reads
    // no peak) is stepped back from halfway, in log, towards the last answered point, up to kMaxRetreats
    // times in a row; it is not a point of the secant.
    constexpr int kMaxRetreats = 3;
    std::optional<double> retreat_to;
    int retreats = 0;
    std::string unanswered;
    while (res.evaluations < o.max_evaluations) {
        const RootSearchPoint cur = res.points.back();
        const char* step = "proportional";
        double next = 0;
        if (retreat_to) {
            next = *retreat_to;
            step = "retreat";
            retreat_to.reset();
        } else {
            if (res.points.size() >= 2) {
                const RootSearchPoint& prev = res.points[res.points.size() - 2];
                const double dl = std::log(cur.parameter) - std::log(prev.parameter);
                const double dr = std::log(cur.response) - std::log(prev.response);
                const double slope = std::abs(dl) > 1e-14 ? dr / dl : 0.0;
                const bool same_side = (cur.response < target) == (prev.response < target);
                if (std::isfinite(slope) && slope > 0) {
                    b = std::clamp(slope, o.min_exponent, o.max_exponent);
                    res.exponent = b;
                    step = "secant";
                } else if (same_side && std::abs(dr) <= 1e-9) {
                    // A flat stretch (a brittle run that never breaks reads the force at its end, whatever
                    // its strength): no slope to follow, so step on as at the start.
                    b = std::clamp(o.prior_exponent, o.min_exponent, o.max_exponent);
                    step = "proportional (flat)";
                } else if (same_side && std::isfinite(slope)) {
                    res.reason = "the response does not increase with the parameter: " + num(prev.response) +
                                 " at " + num(prev.parameter) + " but " + num(cur.response) + " at " +
                                 num(cur.parameter);
                    return res;
                }
            }
            next = cur.parameter * std::pow(target / cur.response, 1.0 / b);

            // Bracket: the largest parameter below the target and the smallest above it.
            const RootSearchPoint* lo = nullptr;
            const RootSearchPoint* hi = nullptr;
            for (const auto& pt : res.points) {
                if (pt.response < target && (!lo || pt.parameter > lo->parameter)) lo = &pt;
                if (pt.response > target && (!hi || pt.parameter < hi->parameter)) hi = &pt;
            }
            if (lo && hi && lo->parameter >= hi->parameter) {
                res.reason = "the response does not increase with the parameter: " + num(lo->response) +
                             " at " + num(lo->parameter) + " but " + num(hi->response) + " at " +
                             num(hi->parameter);
                return res;
            }
            if (lo && hi) {
                const double a = std::log(lo->parameter), c = std::log(hi->parameter);
                const double ln = std::log(next);
                if (force_bisection || !std::isfinite(ln) || ln <= a || ln >= c) {
                    next = std::exp(0.5 * (a + c));
                    step = "bisection";
                }
            } else if (std::isfinite(next)) {
                next = std::clamp(next, cur.parameter / o.max_step_factor, cur.parameter * o.max_step_factor);
            } else {
                next = cur.parameter * (cur.response < target ? o.max_step_factor : 1.0 / o.max_step_factor);
            }
        }
        if (o.min_parameter > 0 && next < o.min_parameter) next = o.min_parameter;
        if (o.max_parameter > 0 && next > o.max_parameter) next = o.max_parameter;
        bool repeated = false;
        for (const auto& pt : res.points) repeated = repeated || std::abs(pt.parameter / next - 1.0) < 1e-12;
        if (repeated) {
            res.reason = "the target needs a value outside [" + num(o.min_parameter) + ", " +
                         num(o.max_parameter) + "] (best " + num(res.best.parameter) + ", error " +
                         pct(res.best.relative_error) + ")";
            return res;
        }

        const double previous_best = std::abs(res.best.relative_error);
        const double r = evaluate(next);
        ++res.evaluations;
        if (!(r > 0) || !std::isfinite(r)) {
            unanswered += (unanswered.empty() ? "" : ", ") + num(r) + " at " + num(next);
            if (++retreats > kMaxRetreats) {
                res.reason = "the response at " + num(next) + " is " + num(r) + ", not a positive number (" +
                             std::to_string(kMaxRetreats) + " steps back towards " + num(cur.parameter) +
                             " gave none either)";
                return res;
            }
            retreat_to = std::exp(0.5 * (std::log(cur.parameter) + std::log(next)));
            continue;
        }
        retreats = 0;
        const RootSearchPoint pt = add(next, r, step);
        if (done(pt)) {
            res.converged = true;
            res.best = pt;
            return res;
        }
        // Two steps in a row that did not halve the best error: bisect next (once bracketed).
        slow_steps = std::abs(pt.relative_error) > 0.5 * previous_best ? slow_steps + 1 : 0;
        force_bisection = slow_steps >= 2;
    }
    const bool all_flat = std::all_of(res.points.begin(), res.points.end(), [&](const RootSearchPoint& p) {
        return std::abs(std::log(p.response) - std::log(res.points.front().response)) <= 1e-9;
    });
    if (all_flat) {
        res.reason = "the response does not change with the parameter (" + num(res.points.front().response) +
                     " from " + num(res.points.front().parameter) + " to " +
                     num(res.points.back().parameter) + ")";
        return res;
    }
    res.reason = "no value within " + pct(o.relative_tolerance).substr(1) + " of the target " + num(target) +
                 " after " + std::to_string(res.evaluations) + " evaluations; best " +
                 num(res.best.parameter) + " gave " + num(res.best.response) + " (error " +
                 pct(res.best.relative_error) + ")" +
                 (unanswered.empty() ? "" : "; the response was not a positive number: " + unanswered);
    return res;
}

}  // namespace gmdem::analysis
