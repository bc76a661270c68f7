// Grip / clamp tags and gauge marks.
#include "engine/specimen/tags.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace gmdem::specimen {

namespace {
// Relative slack for "on the edge" decisions, far above round-off (1e-16) and far below any lattice length.
constexpr double kEdgeTol = 1e-9;
}  // namespace

void tag_grips(Specimen& s, double inner_half_separation_m) {
    const double edge = inner_half_separation_m * (1 + kEdgeTol);
    for (std::size_t k = 0; k < s.size(); ++k) {
        if (s.x[k] < -edge)
            s.tag[k] = Tag::GripFixed;
        else if (s.x[k] > edge)
            s.tag[k] = Tag::GripMoving;
    }
    s.grip_separation = 2 * inner_half_separation_m;
}

void tag_clamped(Specimen& s, double opening_radius_m) {
    const double r2 = opening_radius_m * opening_radius_m * (1 + 2 * kEdgeTol);
    for (std::size_t k = 0; k < s.size(); ++k) {
        if (s.x[k] * s.x[k] + s.y[k] * s.y[k] > r2) s.tag[k] = Tag::Clamped;
    }
    s.opening_radius = opening_radius_m;
}

void set_gauge_marks(Specimen& s, double mark_a_x_m, double mark_b_x_m) {
    const double half_window = 0.5 * s.sphere_diameter * (1 + kEdgeTol);
    s.gauge_mark_a.clear();
    s.gauge_mark_b.clear();
    double sum_a = 0, sum_b = 0;
    for (std::size_t k = 0; k < s.size(); ++k) {
        if (std::abs(s.x[k] - mark_a_x_m) <= half_window) {
            s.gauge_mark_a.push_back(static_cast<std::uint32_t>(k));
            sum_a += s.x[k];
        }
        if (std::abs(s.x[k] - mark_b_x_m) <= half_window) {
            s.gauge_mark_b.push_back(static_cast<std::uint32_t>(k));
            sum_b += s.x[k];
        }
    }
    if (s.gauge_mark_a.empty() || s.gauge_mark_b.empty())
        throw std::invalid_argument("a gauge mark holds no sphere");
    s.gauge_mark_separation = sum_b / static_cast<double>(s.gauge_mark_b.size()) -
                              sum_a / static_cast<double>(s.gauge_mark_a.size());
}

}  // namespace gmdem::specimen
