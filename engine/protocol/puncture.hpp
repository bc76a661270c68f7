#pragma once
// ASTM D4833 index puncture: the disc is clamped outside the ring opening and the rigid probe (8 mm flat end,
// 45-degree chamfer) is pushed down through its centre; the puncture resistance is the maximum force.
#include "engine/protocol/loading.hpp"
#include "engine/protocol/quasi_static_peak.hpp"
#include "engine/specimen/specimen.hpp"

namespace gmdem::protocol {

class PunctureDriver final : public LoadingDriver {
  public:
    void start(Simulation& sim) override;
    void set_speed(Simulation& sim, double speed_m_s) override;
    double travel(const Simulation& sim) const override;
    double force(const Simulation& sim) const override;

  private:
    double face_z0_ = 0;
    double speed_ = 0;
};

struct PunctureMetrics {
    double puncture_resistance_N = 0;
    double displacement_at_peak_mm = 0;
};
PunctureMetrics puncture_metrics(const PeakReading& peak);  // read at quasi_static_peak.hpp's peak

}  // namespace gmdem::protocol
