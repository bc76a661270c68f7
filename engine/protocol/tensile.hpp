#pragma once
// ASTM D6693 tensile test: spheres in the grip zones move rigidly, the left grip is fixed and the right one
// is pulled along +x at constant (numerical) speed. Strain is D6693's (grip displacement over the 33 mm yield
// gauge length, Note 1) and, separately, an extensometer strain from the gauge-mark spheres.
#include "engine/protocol/loading.hpp"
#include "engine/protocol/quasi_static_peak.hpp"
#include "engine/specimen/specimen.hpp"

namespace gmdem::protocol {

class TensileDriver final : public LoadingDriver {
  public:
    explicit TensileDriver(const specimen::Specimen& s);
    void start(Simulation& sim) override;
    void set_speed(Simulation& sim, double speed_m_s) override;
    double travel(const Simulation& sim) const override;
    double force(const Simulation& sim) const override;
    double reaction(const Simulation& sim) const override;
    double gauge_strain(const Simulation& sim) const override;

  private:
    const specimen::Specimen& spec_;
    double grip_x0_ = 0;            // mean x of the moving grip at the start
    std::uint32_t grip_probe_ = 0;  // one sphere of the moving grip (they move rigidly)
    double mark_separation0_ = 0;
    double mean_x(const Simulation& sim, const std::vector<std::uint32_t>& idx) const;
};

// Index metrics of a tensile curve (D6693 section 11: yield strength per width, elongation at yield).
struct TensileMetrics {
    double peak_force_N = 0;
    double yield_strength_kN_per_m = 0;  // peak force / narrow width
    double elongation_at_yield = 0;      // D6693: grip displacement at peak / gauge length
    double elongation_at_yield_extensometer = 0;
    double secant_modulus_MPa = 0;   // stress at yield / D6693 strain at yield, nominal thickness
    double initial_modulus_MPa = 0;  // least-squares tangent over 1 % D6693 strain from the first equilibrium
    double displacement_at_peak_mm = 0;
};
// Read at `peak` (quasi_static_peak.hpp); the initial modulus from the points in equilibrium (kinetic /
// elastic energy below threshold) up to it.
TensileMetrics tensile_metrics(const LoadingResult& r, const specimen::Specimen& s, const PeakReading& peak,
                               double threshold);

}  // namespace gmdem::protocol
