#include "engine/analysis/curve_features.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace gmdem::analysis {

double Curve::at(double xq, bool zero_beyond_end) const {
    if (x.empty()) return 0;
    if (xq <= x.front()) return y.front();
    if (xq > x.back()) return zero_beyond_end ? 0.0 : y.back();
    const auto it = std::upper_bound(x.begin(), x.end(), xq);
    const std::size_t j = static_cast<std::size_t>(it - x.begin());
    const std::size_t i = j - 1;
    if (j >= x.size()) return y.back();
    const double dx = x[j] - x[i];
    if (!(dx > 0)) return y[j];
    const double t = (xq - x[i]) / dx;
    return y[i] + t * (y[j] - y[i]);
}

Curve curve_from_rows(const nlohmann::json& rows, const std::string& pointer) {
    if (!rows.is_array() || rows.size() < 3)
        throw std::invalid_argument(pointer + ": a curve needs at least 3 rows");
    std::vector<std::pair<double, double>> pts;
    pts.reserve(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto& r = rows[i];
        if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number())
            throw std::invalid_argument(pointer + "/" + std::to_string(i) + ": a row is [x, y], two numbers");
        const double a = r[0].get<double>(), b = r[1].get<double>();
        if (!std::isfinite(a) || !std::isfinite(b))
            throw std::invalid_argument(pointer + "/" + std::to_string(i) + ": values must be finite");
        pts.emplace_back(a, b);
    }
    std::stable_sort(pts.begin(), pts.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
    Curve c;
    for (const auto& [a, b] : pts) {
        c.x.push_back(a);
        c.y.push_back(b);
    }
    return c;
}

namespace {

std::size_t argmax(const Curve& c) {
    return static_cast<std::size_t>(std::max_element(c.y.begin(), c.y.end()) - c.y.begin());
}

}  // namespace

namespace {

std::size_t last_near_peak(const Curve& c) {  // the last point at or above 0.95 x peak
    const std::size_t ip = argmax(c);
    std::size_t last = ip;
    for (std::size_t i = ip; i < c.size(); ++i)
        if (c.y[i] >= 0.95 * c.y[ip]) last = i;
    return last;
}

std::size_t break_index(const Curve& c) {  // the first point after last_near_peak below 0.1 x peak, or size()
    const double peak = c.y[argmax(c)];
    for (std::size_t i = last_near_peak(c) + 1; i < c.size(); ++i)
        if (c.y[i] < 0.1 * peak) return i;
    return c.size();
}

// A curve that breaks at its peak: it falls from 0.95 x peak to below 0.1 x peak within 5 % more strain.
bool breaks_at_peak(const Curve& c) {
    const std::size_t l = last_near_peak(c), b = break_index(c);
    return b < c.size() && c.x[b] - c.x[l] <= 0.05 * c.x[l];
}

// The peak's index, robustly against noise on a flat top: at the break for a curve that breaks at its peak,
// else the first point within 2 % of the peak (the yield point of a curve that then draws or drops).
std::size_t peak_index(const Curve& c) {
    if (breaks_at_peak(c)) return last_near_peak(c);
    const std::size_t ip = argmax(c);
    for (std::size_t i = 0; i <= ip; ++i)
        if (c.y[i] >= 0.98 * c.y[ip]) return i;
    return ip;
}

}  // namespace

CurveFeatures curve_features(const Curve& c) {
    CurveFeatures f;
    if (c.x.empty()) return f;
    const auto ip = static_cast<std::size_t>(std::max_element(c.y.begin(), c.y.end()) - c.y.begin());
    f.peak = c.y[ip];
    f.x_at_peak = c.x[ip];
    f.x_at_peak = c.x[peak_index(c)];
    f.secant_slope = f.x_at_peak > 0 ? f.peak / f.x_at_peak : 0.0;
    // Initial slope: least squares through the rising branch's points below a quarter of the peak.
    std::vector<double> xs, ys;
    for (std::size_t i = 0; i <= ip; ++i)
        if (c.y[i] <= 0.25 * f.peak) {
            xs.push_back(c.x[i]);
            ys.push_back(c.y[i]);
        } else if (xs.size() >= 3) {
            break;
        }
    if (xs.size() < 3) {  // too few points below a quarter: take the first three of the rising branch
        xs.assign(c.x.begin(), c.x.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(ip + 1, 3)));
        ys.assign(c.y.begin(), c.y.begin() + static_cast<std::ptrdiff_t>(xs.size()));
    }
    if (xs.size() >= 2) {
        const double n = static_cast<double>(xs.size());
        const double mx = std::accumulate(xs.begin(), xs.end(), 0.0) / n;
        const double my = std::accumulate(ys.begin(), ys.end(), 0.0) / n;
        double sxx = 0, sxy = 0;
        for (std::size_t i = 0; i < xs.size(); ++i) {
            sxx += (xs[i] - mx) * (xs[i] - mx);
            sxy += (xs[i] - mx) * (ys[i] - my);
        }
        f.initial_slope = sxx > 0 ? sxy / sxx : 0.0;
    }
    f.post_peak_fraction = post_peak_fraction_on(c, c, false);
    return f;
}

YieldDrop yield_drop(const Curve& c, double min_drop) {
    YieldDrop d;
    const std::size_t end = c.x.empty() ? 0 : break_index(c);
    if (end < 8) return d;
    std::vector<double> s(end);  // 5-point moving mean, shorter at the ends
    for (std::size_t i = 0; i < end; ++i) {
        const std::size_t a = i < 2 ? 0 : i - 2, b = std::min(end - 1, i + 2);
        double sum = 0;
        for (std::size_t j = a; j <= b; ++j) sum += c.y[j];
        s[i] = sum / static_cast<double>(b - a + 1);
    }
    std::size_t upper = 0, crossed = end;
    for (std::size_t i = 1; i < end; ++i) {
        if (s[i] > s[upper]) upper = i;
        if (s[upper] > 0 && s[i] <= (1 - min_drop) * s[upper]) {  // the first drop deep enough
            crossed = i;
            break;
        }
    }
    if (crossed == end) return d;
    std::size_t lower = crossed;
    for (std::size_t i = crossed; i < end; ++i)
        if (s[i] < s[lower]) lower = i;
    d.drop_fraction = 1 - s[lower] / s[upper];
    d.x_upper = c.x[upper];
    // The drop's end: where 90 % of it is done (the lowest point of a noisy plateau can lie far along it).
    std::size_t done = lower;
    for (std::size_t i = upper; i <= lower; ++i)
        if (s[upper] - s[i] >= 0.9 * (s[upper] - s[lower])) {
            done = i;
            break;
        }
    d.x_lower = c.x[done];
    // A drop into the break is fracture, not a neck: the loaded range must go on past the drop for at least
    // half the strain at the upper yield point (the specimen draws).
    d.found = c.x[end - 1] - c.x[crossed] >= 0.5 * c.x[upper];
    return d;
}

std::size_t post_peak_start(const Curve& measured) {
    return measured.x.empty() ? 0 : peak_index(measured);
}

std::size_t loaded_end(const Curve& measured) {
    return measured.x.empty() ? 0 : break_index(measured);
}

double post_peak_fraction_on(const Curve& model, const Curve& measured, bool zero_beyond_end) {
    if (measured.x.empty()) return -1;
    const std::size_t ip = post_peak_start(measured);
    const double peak = measured.y[argmax(measured)];
    if (!(peak > 0) || measured.size() - ip - 1 < 3) return -1;
    double s = 0;
    std::size_t n = 0;
    for (std::size_t i = ip + 1; i < measured.size(); ++i, ++n)
        s += model.at(measured.x[i], zero_beyond_end) / peak;
    return s / static_cast<double>(n);
}

ComparedPoints::ComparedPoints(const Curve& model, bool model_broke, const Curve& measured)
    : measured_(&measured) {
    end_ = loaded_end(measured);
    x_end_ = end_ < measured.size() ? measured.x[end_] : 1e300;
    if (measured.x.empty()) return;
    band_ = 0.03 * std::max(0.0, measured.x[argmax(measured)]);
    if (end_ < measured.size()) measured_break_ = measured.x[end_];
    if (model_broke && !model.x.empty()) {
        const std::size_t me = loaded_end(model);
        model_break_ = me < model.size() ? model.x[me] : model.x_end();
    }
}

bool ComparedPoints::at(double x) const {
    if (x >= x_end_) return false;
    return std::abs(x - model_break_) >= band_ && std::abs(x - measured_break_) >= band_;
}

bool ComparedPoints::operator()(std::size_t i) const {
    return i < end_ && at(measured_->x[i]);
}

namespace {

template <class F>
void over_range(const Curve& model, bool broke, const Curve& measured, double lo, double hi, F&& f) {
    const CurveFeatures m = curve_features(measured);
    const double xp = m.x_at_peak > 0 ? m.x_at_peak : 1.0;
    const ComparedPoints compared(model, broke, measured);
    for (std::size_t i = 0; i < measured.size(); ++i) {
        const double r = measured.x[i] / xp;
        if (r >= lo && r < hi && compared(i)) f(i, m.peak);
    }
}

}  // namespace

double normalised_rmse(const Curve& model, const Curve& measured, bool zero_beyond_end, double lo,
                       double hi) {
    double s = 0;
    std::size_t n = 0;
    over_range(model, zero_beyond_end, measured, lo, hi, [&](std::size_t i, double peak) {
        const double d = (model.at(measured.x[i], zero_beyond_end) - measured.y[i]) / peak;
        s += d * d;
        ++n;
    });
    return n ? std::sqrt(s / static_cast<double>(n)) : 0.0;
}

double mean_residual(const Curve& model, const Curve& measured, bool zero_beyond_end, double lo, double hi) {
    double s = 0;
    std::size_t n = 0;
    over_range(model, zero_beyond_end, measured, lo, hi, [&](std::size_t i, double peak) {
        s += (model.at(measured.x[i], zero_beyond_end) - measured.y[i]) / peak;
        ++n;
    });
    return n ? s / static_cast<double>(n) : 0.0;
}

Curve residual_curve(const Curve& model, const Curve& measured, bool zero_beyond_end) {
    Curve r;
    over_range(model, zero_beyond_end, measured, 0.0, 1e300, [&](std::size_t i, double peak) {
        r.x.push_back(measured.x[i]);
        r.y.push_back((model.at(measured.x[i], zero_beyond_end) - measured.y[i]) / peak);
    });
    return r;
}

double point_noise(const Curve& measured) {
    const std::size_t end = loaded_end(measured);
    if (end < 5) return 0.0;
    const double peak = measured.y[argmax(measured)];
    if (!(peak > 0)) return 0.0;
    std::vector<double> r;
    for (std::size_t i = 1; i + 1 < end; ++i) {
        const double span = measured.x[i + 1] - measured.x[i - 1];
        if (!(span > 0)) continue;
        const double w_next = (measured.x[i] - measured.x[i - 1]) / span, w_prev = 1.0 - w_next;
        const double line = w_prev * measured.y[i - 1] + w_next * measured.y[i + 1];
        r.push_back(std::abs(measured.y[i] - line) / std::sqrt(1.0 + w_prev * w_prev + w_next * w_next));
    }
    if (r.size() < 3) return 0.0;
    std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
    return 1.4826 * r[r.size() / 2] / peak;
}

Curve thinned(const Curve& measured, std::size_t n) {
    const std::size_t end = loaded_end(measured);
    if (end <= n || n < 3) {
        Curve c;
        c.x.assign(measured.x.begin(), measured.x.begin() + static_cast<std::ptrdiff_t>(end));
        c.y.assign(measured.y.begin(), measured.y.begin() + static_cast<std::ptrdiff_t>(end));
        return c;
    }
    const std::size_t ip = argmax(measured);
    std::vector<std::size_t> keep;
    for (std::size_t k = 0; k < n; ++k) keep.push_back(k * (end - 1) / (n - 1));
    keep.push_back(ip);
    std::sort(keep.begin(), keep.end());
    keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
    Curve c;
    for (const std::size_t i : keep) {
        c.x.push_back(measured.x[i]);
        c.y.push_back(measured.y[i]);
    }
    return c;
}

}  // namespace gmdem::analysis
