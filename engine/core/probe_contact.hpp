#pragma once
// The puncture probe (probe.hpp's rod) against the free spheres: a penalty spring along the surface normal,
// optional history-free friction, a candidate list kept with a Verlet skin, and a guard that puts a centre
// that ended a step inside the rod back on its surface. Both kernels of bonded_model.hpp use it: the
// reference adds the forces after the bond sums (apply); the slot kernels compute them before their pass
// (forces_of), add those of free non-deferred spheres in the pass and the rest after (finish_forces), in the
// same order, so the two are bit-identical.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/aligned_vector.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/probe.hpp"
#include "engine/core/unbonded_contacts.hpp"
#include "engine/core/vec3.hpp"

namespace gmdem {

struct ProbeState {
    bool present = false;
    ProbeGeometry geometry;
    double face_z = 0;         // [m]
    double velocity_z = 0;     // [m/s]
    double stiffness_N_m = 0;  // penalty stiffness
    double tan_phi = 0;        // probe-sphere friction
    double force_z = 0;        // force the spheres exert on the probe along z at the last step [N]
    double ks_N_m = 0;         // tangential penalty stiffness (friction only)
};

class ProbeContact {
  public:
    ProbeState& state() { return state_; }
    const ProbeState& state() const { return state_; }
    bool present() const { return state_.present; }
    double energy_J() const { return energy_J_; }
    // How many times the candidate list was rebuilt (the slot kernels re-pick their deferred spheres then).
    std::size_t builds() const { return builds_; }

    // Rebuilds the candidate list when the probe or any sphere may have moved half the skin since the last.
    void prepare(const Particles& p, const UnbondedContacts& contacts, double dt, double max_speed);
    // Reference kernel: the probe's force on every touching candidate added to its sum, in candidate order.
    void apply(Particles& p);
    // Moves the face by one step and keeps every centre out of the rod.
    void advance(Particles& p, double dt);

    // Slot kernels: per-sphere arrays (n_pad long) of the forces added in the pass.
    void init_pass_arrays(std::size_t n_pad);
    // Free candidates that are not deferred get their force in the pass; called when the candidates change.
    void select_pass_spheres(const Particles& p, const std::vector<std::uint8_t>& deferred_flag);
    // The forces on the candidates among spheres [i0, i1), from x_n and v_n, before the pass moves them.
    void forces_of(const Particles& p, std::size_t i0, std::size_t i1);
    // After the pass: the total and energy in candidate order, and the forces of the deferred candidates.
    void finish_forces(Particles& p);
    const std::uint8_t* pass_flag() const { return pass_flag_.data(); }
    const double* pass_force_x() const { return pass_fx_.data(); }
    const double* pass_force_y() const { return pass_fy_.data(); }
    const double* pass_force_z() const { return pass_fz_.data(); }

  private:
    ProbeState state_;
    std::vector<std::uint32_t> candidates_;  // ascending sphere indices within reach of the rod
    std::size_t builds_ = 0;
    double skin_used_ = 1e300;  // how far spheres may have moved since the last build [m]
    double face_at_build_ = 0;  // face_z at the last build [m]
    double energy_J_ = 0;       // penalty energy at the last step
    // Slot kernels, per candidate this step: the force, its energy, whether it touches.
    std::vector<Vec3> candidate_force_;
    std::vector<double> candidate_energy_;
    std::vector<std::uint8_t> candidate_touches_;
    // Slot kernels, per sphere: the force the pass adds (pass_flag_ set), and the spheres flagged.
    KernelVector<double> pass_fx_, pass_fy_, pass_fz_;
    KernelVector<std::uint8_t> pass_flag_;
    std::vector<std::uint32_t> pass_flagged_;

    void rebuild_candidates(const Particles& p, const UnbondedContacts& contacts, double dt);
    // The probe's force on free sphere i and its penalty energy; false when they do not touch.
    bool force_on(const Particles& p, std::uint32_t i, Vec3& f, double& energy) const;
    void keep_out(Particles& p);
};

}  // namespace gmdem
