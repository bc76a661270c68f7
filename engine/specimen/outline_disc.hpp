#pragma once
// Disc outline centred at the origin (centre-inside): the ASTM D4833 specimen as modelled.
#include "engine/specimen/outline.hpp"

namespace gmdem::specimen {

class DiscOutline final : public Outline {
  public:
    explicit DiscOutline(double radius_m);
    bool contains(double x_m, double y_m) const override;
    Box2 bounds() const override;
    double radius_m() const { return radius_m_; }

  private:
    double radius_m_ = 0;
};

}  // namespace gmdem::specimen
