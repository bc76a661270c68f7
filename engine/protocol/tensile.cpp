#include "engine/protocol/tensile.hpp"

#include <stdexcept>

namespace gmdem::protocol {

TensileDriver::TensileDriver(const specimen::Specimen& s) : spec_(s) {
    bool found = false;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.tag[i] == specimen::Tag::GripMoving) {
            grip_probe_ = static_cast<std::uint32_t>(i);
            found = true;
            break;
        }
    bool fixed = false;
    for (auto t : s.tag) fixed = fixed || t == specimen::Tag::GripFixed;
    if (!found || !fixed)
        throw std::invalid_argument("specimen: a tensile specimen needs spheres in both grips");
    if (!(s.gauge_length > 0)) throw std::invalid_argument("specimen: the gauge length must be > 0");
}

double TensileDriver::mean_x(const Simulation& sim, const std::vector<std::uint32_t>& idx) const {
    double s = 0;
    for (auto i : idx) s += sim.particles().x[i];
    return idx.empty() ? 0 : s / static_cast<double>(idx.size());
}

void TensileDriver::start(Simulation& sim) {
    grip_x0_ = sim.particles().x[grip_probe_];
    mark_separation0_ = mean_x(sim, spec_.gauge_mark_b) - mean_x(sim, spec_.gauge_mark_a);
    sim.set_group_velocity(kFixed, Vec3{});
}

void TensileDriver::set_speed(Simulation& sim, double v) {
    sim.set_group_velocity(kMoving, Vec3{v, 0, 0});
}
double TensileDriver::travel(const Simulation& sim) const {
    return sim.particles().x[grip_probe_] - grip_x0_;
}
// The bonds pull the moving grip back (-x); the machine holds it with the opposite force.
double TensileDriver::force(const Simulation& sim) const {
    return -sim.group_force(kMoving).x;
}
double TensileDriver::reaction(const Simulation& sim) const {
    return sim.group_force(kFixed).x;
}
double TensileDriver::gauge_strain(const Simulation& sim) const {
    if (spec_.gauge_mark_a.empty() || spec_.gauge_mark_b.empty() || mark_separation0_ <= 0) return 0;
    return (mean_x(sim, spec_.gauge_mark_b) - mean_x(sim, spec_.gauge_mark_a)) / mark_separation0_ - 1.0;
}

TensileMetrics tensile_metrics(const LoadingResult& r, const specimen::Specimen& s, const PeakReading& peak,
                               double threshold) {
    TensileMetrics m;
    m.peak_force_N = peak.force_N;
    m.yield_strength_kN_per_m = peak.force_N / s.narrow_width / 1e3;  // N/m -> kN/m
    m.elongation_at_yield = peak.travel_m / s.gauge_length;
    m.elongation_at_yield_extensometer = peak.gauge_strain;
    m.displacement_at_peak_mm = peak.travel_m * 1e3;
    const double area = s.narrow_width * s.nominal_thickness;
    if (m.elongation_at_yield > 0) m.secant_modulus_MPa = peak.force_N / area / m.elongation_at_yield / 1e6;
    // Least-squares slope through the origin-free line over 1 % strain from the first point in equilibrium:
    // in a dynamic run the start-up is a transient (kinetic energy above the threshold), not the material's
    // slope.
    const std::size_t first = first_equilibrium_point(r, threshold);
    const double e0 = first < r.curve.size() ? std::max(r.curve[first].travel_m / s.gauge_length, 0.0) : 0.0;
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = first; i < r.curve.size(); ++i) {
        const CurvePoint& c = r.curve[i];
        const double e = c.travel_m / s.gauge_length;
        if (e <= 0 || e > e0 + 0.01 || c.step > peak.step) continue;
        if (!in_equilibrium(c, threshold)) continue;
        const double sigma = c.force_N / area;
        n += 1;
        sx += e;
        sy += sigma;
        sxx += e * e;
        sxy += e * sigma;
    }
    if (n >= 3 && (n * sxx - sx * sx) > 0)
        m.initial_modulus_MPa = (n * sxy - sx * sy) / (n * sxx - sx * sx) / 1e6;
    return m;
}

}  // namespace gmdem::protocol
