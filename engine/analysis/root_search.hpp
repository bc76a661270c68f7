#pragma once
// One-parameter root search for a positive, increasing, near-proportional response r(p) (the paper's
// figures 6 and 7: sheet modulus ~ E_i, peak ~ Cn = Cs): find p with |r(p) / target - 1| <= tolerance.
//
// Steps are taken on a local power law r ~ p^b in log-log space: the first step is proportional
// (b = prior_exponent, 1 by default: p1 = p0 target / r0), the next ones secant (b from the two latest
// points). Safeguards: b is clamped to [min_exponent, max_exponent] (and falls back to the prior when the
// two points do not give a positive slope); once the target is bracketed, a step that leaves the bracket
// (or follows two steps that did not halve the error) is replaced by log-space bisection; before that, one
// step changes p by at most max_step_factor; a step that leaves the response unchanged (a flat stretch) is
// followed by a proportional one; a trial with no positive response is stepped back from, halfway in log
// towards the last answered point (at most 3 times in a row). A near-proportional response converges in
// 2-4 evaluations.
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gmdem::analysis {

struct RootSearchOptions {
    double target = 0;                 // the response to reach (> 0)
    double relative_tolerance = 0.01;  // |r / target - 1| <= this
    int max_evaluations = 8;           // new evaluations (the given start point is not counted)
    double prior_exponent = 1.0;       // b of the first step
    double min_exponent = 0.1;
    double max_exponent = 10.0;
    double max_step_factor = 10.0;  // before bracketing: p changes by at most this factor per step
    double min_parameter = 0;       // > 0: never evaluate below this
    double max_parameter = 0;       // > 0: never evaluate above this
};

struct RootSearchPoint {
    double parameter = 0;
    double response = 0;
    double relative_error = 0;  // response / target - 1
    std::string step;           // "start", "proportional", "secant", "bisection", "retreat"
};

struct RootSearchResult {
    bool converged = false;
    RootSearchPoint best;                 // the point with the smallest |relative_error|
    std::vector<RootSearchPoint> points;  // every point, start first
    int evaluations = 0;                  // new evaluations made
    double exponent = 1.0;                // last local power-law exponent b (a prior for a later search)
    std::string reason;                   // why it did not converge (empty when converged)
};

// evaluate(p) -> r(p); it may throw (the search does not catch). start: an already evaluated point
// (parameter, response), e.g. the last run of the previous stage; nullopt: evaluate start_parameter first
// (counted). Never throws for a bad response: a response <= 0 or not finite ends the search with a reason.
RootSearchResult root_search(const std::function<double(double)>& evaluate, double start_parameter,
                             std::optional<double> start_response, const RootSearchOptions& options);

}  // namespace gmdem::analysis
