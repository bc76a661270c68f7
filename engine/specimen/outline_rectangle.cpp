// Rectangle outline: |x| <= L/2 and |y| <= W/2 on the sphere centre.
#include "engine/specimen/outline_rectangle.hpp"

#include <cmath>
#include <stdexcept>

namespace gmdem::specimen {

RectangleOutline::RectangleOutline(double length_m, double width_m)
    : half_length_m_(length_m / 2), half_width_m_(width_m / 2) {
    if (!(length_m > 0) || !(width_m > 0)) throw std::invalid_argument("rectangle sides must be positive");
}

bool RectangleOutline::contains(double x_m, double y_m) const {
    return std::abs(x_m) <= half_length_m_ * (1 + kOutlineEdgeTol) &&
           std::abs(y_m) <= half_width_m_ * (1 + kOutlineEdgeTol);
}

Box2 RectangleOutline::bounds() const {
    return {-half_length_m_, half_length_m_, -half_width_m_, half_width_m_};
}

}  // namespace gmdem::specimen
