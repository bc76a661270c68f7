// ASTM D638 Type IV outline with the reverse-curve transition derived in outline_d6693.hpp.
#include "engine/specimen/outline_d6693.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gmdem::specimen {

TypeIVOutline::TypeIVOutline(const TypeIVDimsMm& dims, double scale, double half_length_m) {
    const double k = scale * 1e-3;  // mm -> m, scaled
    w_ = dims.narrow_width / 2 * k;
    wo_ = dims.overall_width / 2 * k;
    r_ = dims.fillet_radius * k;
    ro_ = dims.outer_radius * k;
    x_n_ = dims.narrow_length / 2 * k;
    x_end_ = dims.overall_length / 2 * k;
    half_length_ = std::min(half_length_m, x_end_);
    if (!(w_ > 0) || !(wo_ > w_) || !(r_ > 0) || !(ro_ > 0) || !(half_length_ > 0))
        throw std::invalid_argument("Type IV dimensions are inconsistent");
    // (R + RO)(1 - cos t) = (WO - W)/2: the two tangent arcs together rise by the half-width step.
    const double cos_t = 1.0 - (wo_ - w_) / (r_ + ro_);
    if (!(cos_t > 0)) throw std::invalid_argument("Type IV radii too small for the width step");
    const double sin_t = std::sqrt(1.0 - cos_t * cos_t);
    x_t_ = x_n_ + r_ * sin_t;
    x_w_ = x_n_ + (r_ + ro_) * sin_t;
    if (x_w_ > x_end_) throw std::invalid_argument("Type IV transition longer than the specimen");
}

double TypeIVOutline::half_width_m(double x_m) const {
    const double x = std::abs(x_m);
    if (x > x_end_) return 0.0;
    if (x <= x_n_) return w_;  // narrow section, D638 Fig. 1 W
    if (x <= x_t_) {           // arc 1 (fillet R), centre (L/2, W/2 + R)
        const double dx = x - x_n_;
        return w_ + r_ - std::sqrt(std::max(0.0, r_ * r_ - dx * dx));
    }
    if (x <= x_w_) {  // arc 2 (outer radius RO), centre (x_w, WO/2 - RO)
        const double dx = x_w_ - x;
        return wo_ - ro_ + std::sqrt(std::max(0.0, ro_ * ro_ - dx * dx));
    }
    return wo_;  // wide tab, D638 Fig. 1 WO
}

bool TypeIVOutline::contains(double x_m, double y_m) const {
    return std::abs(x_m) <= half_length_ * (1 + kOutlineEdgeTol) &&
           std::abs(y_m) <= half_width_m(x_m) * (1 + kOutlineEdgeTol);
}

Box2 TypeIVOutline::bounds() const {
    const double hw = std::max(half_width_m(half_length_), w_);
    return {-half_length_, half_length_, -hw, hw};
}

}  // namespace gmdem::specimen
