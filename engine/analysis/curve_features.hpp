#pragma once
// A force-displacement (or force-strain) curve and the features the discrepancy analysis compares:
// peak, abscissa at peak, initial slope, mean post-peak force, and the normalised error between two curves.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gmdem::analysis {

struct Curve {
    std::vector<double> x;  // non-decreasing after construction (sorted by x, stable)
    std::vector<double> y;

    std::size_t size() const { return x.size(); }
    double x_end() const { return x.empty() ? 0.0 : x.back(); }
    // Linear interpolation; 0 beyond the last point when `zero_beyond_end` (a specimen that broke and was no
    // longer recorded carries no force), else the last value.
    double at(double xq, bool zero_beyond_end) const;
};

// Rows of [x, y] pairs; throws std::invalid_argument(pointer + reason) on non-finite values or < 3 rows.
Curve curve_from_rows(const nlohmann::json& rows, const std::string& pointer);

struct CurveFeatures {
    double peak = 0;  // the largest y
    double x_at_peak =
        0;  // at the break for a curve that breaks at its peak, else the first point >= 0.98 peak
    double initial_slope =
        0;  // least-squares slope of the rising branch where y <= 0.25 peak (at least 3 points)
    double secant_slope = 0;  // peak / x_at_peak
    // Mean of y / peak over (x_at_peak, x_end] of the curve it is measured on; -1 when that range holds fewer
    // than 3 points of the measured curve (nothing measured after the peak).
    double post_peak_fraction = -1;
};

CurveFeatures curve_features(const Curve& c);

// A yield drop (the neck): on the curve smoothed over 5 points, the first maximum after which the force falls
// by at least `min_drop` of it and then no longer falls to a break (the specimen draws). `found` false on a
// curve that rises to its end, breaks from its peak, or falls less.
struct YieldDrop {
    bool found = false;
    double drop_fraction = 0;  // 1 - (lowest force after the upper yield point) / (upper yield force)
    double x_upper = 0;        // abscissa of the upper yield point
    double x_lower = 0;        // abscissa where 90 % of the drop is done
};
YieldDrop yield_drop(const Curve& c, double min_drop = 0.05);

// Where a measured curve's post-peak range starts: the last point at or above 0.95 x peak (on a flat-topped
// or noisy curve the largest value can fall well before the yield point).
std::size_t post_peak_start(const Curve& measured);
// One past the last point of the loaded range: the curve up to its break (the first point after the post-peak
// start below 0.1 x peak); a broken specimen's record after that carries no force and no information but the
// break strain, which the abscissa at peak already measures.
std::size_t loaded_end(const Curve& measured);

// The mean of model(x) / peak over the points of `measured` after post_peak_start (the same range as
// curve_features(measured).post_peak_fraction); -1 when that range holds fewer than 3 points.
double post_peak_fraction_on(const Curve& model, const Curve& measured, bool zero_beyond_end);

// Whether a measured point is compared with the model. Points beyond the measured curve's loaded range are
// not; nor are points within 3 % of the measured abscissa at peak of either curve's break (the model's
// when `model_broke`), where a strain offset of one recording interval would swing the residual between 0
// and the whole peak: the break's position is compared by the error in strain at peak instead.
class ComparedPoints {
  public:
    ComparedPoints(const Curve& model, bool model_broke, const Curve& measured);
    bool operator()(std::size_t i) const;  // i: index into the measured curve
    bool at(double x) const;               // the same test by abscissa (for points of a thinned copy)

  private:
    std::size_t end_ = 0;
    double x_end_ = 0, band_ = 0, model_break_ = 1e300, measured_break_ = 1e300;
    const Curve* measured_ = nullptr;
};

// Root mean square of (model(x_i) - measured_i) / measured peak over the compared points (ComparedPoints),
// optionally over
// the points with lo <= x_i / x_at_peak < hi only. Returns 0 when no point falls in the range.
double normalised_rmse(const Curve& model, const Curve& measured, bool zero_beyond_end, double lo = 0,
                       double hi = 1e300);

// Mean signed (model - measured) / measured peak over the compared points with lo <= x / x_at_peak < hi.
double mean_residual(const Curve& model, const Curve& measured, bool zero_beyond_end, double lo, double hi);

// The residual along the measured curve: (model(x_i) - measured_i) / measured peak at each compared point
// (ComparedPoints), as a curve over the measured abscissae.
Curve residual_curve(const Curve& model, const Curve& measured, bool zero_beyond_end);

// The point noise along a measured curve, / its peak: each interior point of the loaded range against the
// line through its neighbours (for white noise of sd s that residual has sd s sqrt(1 + w1^2 + w2^2), w the
// interpolation weights), robustly (1.4826 x the median absolute residual, so a yield knee or a break does
// not count as noise). 0 for fewer than 5 points.
double point_noise(const Curve& measured);

// Picks at most n points of the loaded range of `measured` evenly by index (always the peak and its last
// point).
Curve thinned(const Curve& measured, std::size_t n);

}  // namespace gmdem::analysis
