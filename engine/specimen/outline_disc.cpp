// Disc outline: x^2 + y^2 <= R^2 on the sphere centre.
#include "engine/specimen/outline_disc.hpp"

#include <stdexcept>

namespace gmdem::specimen {

DiscOutline::DiscOutline(double radius_m) : radius_m_(radius_m) {
    if (!(radius_m > 0)) throw std::invalid_argument("disc radius must be positive");
}

bool DiscOutline::contains(double x_m, double y_m) const {
    return x_m * x_m + y_m * y_m <= radius_m_ * radius_m_ * (1 + 2 * kOutlineEdgeTol);
}

Box2 DiscOutline::bounds() const {
    return {-radius_m_, radius_m_, -radius_m_, radius_m_};
}

}  // namespace gmdem::specimen
