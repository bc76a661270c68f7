#pragma once
// Wraps one compiled BondedModel<Law, Rotations> behind the Simulation interface.
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/core/bond_law_rate_dependent.hpp"
#include "engine/core/bonded_model.hpp"
#include "engine/core/simulation.hpp"

namespace gmdem {

template <class Law, bool Rotations>
class SimulationImpl final : public Simulation {
  public:
    SimulationImpl(const Material& m, const specimen::Specimen& s, const SimulationOptions& o) {
        const std::size_t n = s.size();
        auto& p = model_.particles();
        p.resize(n, Rotations);
        // Masses x the conditions' stiffness factor keep the run's dynamics the unscaled model's
        // (material.hpp).
        const double mass_factor = m.mass_follows_bond_stiffness ? uniform_stiffness_factor<Law>(m) : 1.0;
        for (std::size_t i = 0; i < n; ++i) {
            p.x[i] = p.x0[i] = s.x[i];
            p.y[i] = p.y0[i] = s.y[i];
            p.z[i] = p.z0[i] = s.z[i];
            const double r = s.radius[i];
            p.radius[i] = r;
            const double mass =
                m.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r * o.mass_scaling * mass_factor;
            p.mass[i] = mass;
            p.inv_mass[i] = 1.0 / mass;
            p.inv_inertia[i] = 1.0 / (0.4 * mass * r * r);
            switch (s.tag[i]) {
                case specimen::Tag::GripFixed:
                case specimen::Tag::Clamped:
                    p.group[i] = kFixed;
                    break;
                case specimen::Tag::GripMoving:
                    p.group[i] = kMoving;
                    break;
                default:
                    p.group[i] = kFree;
                    break;
            }
        }
        model_.init(m, s.bond_i, s.bond_j, 2, o.kernel);
        model_.set_thread_shares(o.thread_shares);
        model_.integration().local_damping = o.local_damping;
        model_.integration().viscous_damping_per_s = o.viscous_damping_per_s;
        if (o.probe) {
            auto& pr = model_.probe();
            pr.present = true;
            pr.geometry = o.probe_geometry;
            double r_min = 1e300;
            for (double r : p.radius) r_min = std::min(r_min, r);
            pr.stiffness_N_m = o.probe_stiffness_factor * m.particle_modulus_Pa * r_min;
            pr.tan_phi = std::tan(o.probe_friction_angle_rad);
            pr.face_z = 1e300;
        }
        critical_dt_ = model_.critical_timestep();
        if (!std::isfinite(critical_dt_) || critical_dt_ <= 0)
            throw std::invalid_argument(
                "specimen has no free particle with a bond: no time step can be derived");
        model_.integration().dt = o.timestep_safety * critical_dt_;
        weakest_bond_N_ = model_.weakest_bond_strength_N();
    }

    void step() override { model_.step(); }
    void for_each_part(std::size_t n,
                       const std::function<void(std::size_t, std::size_t)>& body) const override {
        model_.for_each_part(n, body);
    }
    const Particles& particles() const override { return model_.particles(); }
    Particles& particles_for_relaxation() override { return model_.particles(); }
    void set_dt(double dt_s) override { model_.integration().dt = dt_s; }
    void set_group_velocity(int g, const Vec3& v) override {
        model_.set_group_velocity(static_cast<std::size_t>(g), v);
    }
    void set_local_damping(double c) override { model_.integration().local_damping = c; }
    double local_damping() const override { return model_.integration().local_damping; }
    Vec3 group_force(int g) const override { return model_.group_force(static_cast<std::size_t>(g)); }
    void set_probe(double face_z, double velocity_z) override {
        model_.probe().face_z = face_z;
        model_.probe().velocity_z = velocity_z;
    }
    double probe_face_z() const override { return model_.probe().face_z; }
    double probe_force_z() const override { return model_.probe().force_z; }
    double kinetic_energy() const override { return model_.kinetic_energy(); }
    double elastic_energy() const override { return model_.elastic_energy(); }
    double external_work() const override { return model_.external_work_J(); }
    double time() const override { return model_.time_s(); }
    double dt() const override { return model_.integration().dt; }
    double critical_timestep() const override { return critical_dt_; }
    std::uint64_t steps() const override { return model_.step_count(); }
    std::uint64_t broken_bonds() const override { return model_.broken_bonds(); }
    double max_bond_utilization() const override { return model_.max_utilization(); }
    double weakest_bond_strength_N() const override { return weakest_bond_N_; }
    std::size_t bonds() const override { return model_.bond_a().size(); }
    const std::vector<std::uint32_t>& bond_a() const override { return model_.bond_a(); }
    const std::vector<std::uint32_t>& bond_b() const override { return model_.bond_b(); }
    std::string law_name() const override { return Law::name; }
    BondForces bond_forces() const override {
        BondForces out;
        const std::size_t nb = model_.bond_a().size();
        out.normal_N.resize(nb);
        out.shear_N.resize(nb);
        out.broken.resize(nb);
        for (std::size_t k = 0; k < nb; ++k) {
            out.normal_N[k] = static_cast<float>(model_.bond_normal_force(k));
            out.shear_N[k] = static_cast<float>(model_.bond_shear_force(k));
            out.broken[k] = model_.bond_state(k).status == BondStatus::Bonded ? 0 : 1;
        }
        return out;
    }
    bool finite() const override {
        const auto& p = model_.particles();
        double s = 0;
        for (std::size_t i = 0; i < p.size(); ++i)
            s += p.x[i] + p.y[i] + p.z[i] + p.vx[i] + p.vy[i] + p.vz[i];
        return std::isfinite(s);
    }

    std::size_t memory_bytes() const override { return model_.memory_bytes(); }
    std::string kernel_name() const override { return model_.kernel_description(); }
    std::size_t step_traffic_bytes() const override { return model_.step_traffic_bytes(); }
    std::vector<double> thread_shares() const override { return model_.thread_balance().shares(); }
    std::size_t thread_rebalances() const override { return model_.thread_balance().rebalances(); }

    BondedModel<Law, Rotations>& model() { return model_; }

  private:
    BondedModel<Law, Rotations> model_;
    double critical_dt_ = 0;
    double weakest_bond_N_ = 0;
};

}  // namespace gmdem
