#include "engine/protocol/puncture.hpp"

#include <algorithm>

namespace gmdem::protocol {

void PunctureDriver::start(Simulation& sim) {
    const Particles& p = sim.particles();
    double top = -1e300;
    for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.z[i] + p.radius[i]);
    face_z0_ = top;  // the probe starts touching the top surface
    sim.set_group_velocity(kFixed, Vec3{});
    sim.set_probe(face_z0_, 0.0);
}

void PunctureDriver::set_speed(Simulation& sim, double v) {
    speed_ = v;
    sim.set_probe(sim.probe_face_z(), -v);
}
double PunctureDriver::travel(const Simulation& sim) const {
    return face_z0_ - sim.probe_face_z();
}
double PunctureDriver::force(const Simulation& sim) const {
    return sim.probe_force_z();
}

PunctureMetrics puncture_metrics(const PeakReading& peak) {
    return PunctureMetrics{peak.force_N, peak.travel_m * 1e3};
}

}  // namespace gmdem::protocol
