#pragma once
// Axis-aligned rectangle centred at the origin (centre-inside), length along x.
#include "engine/specimen/outline.hpp"

namespace gmdem::specimen {

class RectangleOutline final : public Outline {
  public:
    RectangleOutline(double length_m, double width_m);
    bool contains(double x_m, double y_m) const override;
    Box2 bounds() const override;

  private:
    double half_length_m_ = 0, half_width_m_ = 0;
};

}  // namespace gmdem::specimen
