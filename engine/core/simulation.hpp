#pragma once
// The protocols drive a simulation through this interface: one virtual call per step, never per bond.
// make_simulation picks the compiled BondedModel for the parameter set's bond law (bond_law_registry.cpp).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/bond_kernel.hpp"
#include "engine/core/bond_status.hpp"
#include "engine/core/material.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/probe.hpp"
#include "engine/specimen/specimen.hpp"

namespace gmdem {

struct ProbeState;
struct Integration;

struct SimulationOptions {
    double local_damping = 0.2;
    double viscous_damping_per_s = 0;
    double timestep_safety = 0.7;          // dt = safety * Gershgorin bound on the critical step
    double mass_scaling = 1.0;             // uniform density scaling
    int threads = 0;                       // 0: leave OpenMP's default
    BondKernel kernel = BondKernel::Auto;  // bond_kernel.hpp: all give the same result; auto is the fastest
    // The threads' shares of a step's work on the slot kernels (thread_balance.hpp): empty, adaptive to the
    // cores' measured speeds; else fixed (normalised). The result never depends on them.
    std::vector<double> thread_shares;
    // Puncture probe (absent for tensile).
    bool probe = false;
    ProbeGeometry probe_geometry;
    double probe_stiffness_factor = 2.0;  // penalty stiffness = factor * E_i * r (YADE: rigid wall -> 2 E r)
    double probe_friction_angle_rad = 0;
};

// Kinematic groups the specimen tags map to.
enum Group : std::uint8_t { kFree = 0, kFixed = 1, kMoving = 2 };

struct BondForces {
    std::vector<float> normal_N;  // > 0 compression
    std::vector<float> shear_N;
    std::vector<std::uint8_t> broken;  // 1 if the bond has broken
};

class Simulation {
  public:
    virtual ~Simulation() = default;
    virtual void step() = 0;
    virtual const Particles& particles() const = 0;
    // Write access for static relaxation (protocol/fire_relaxation.hpp) between steps. A change must keep
    // x - v dt (the position the last force evaluation saw; the shear history counts v dt as the step's
    // displacement): move a sphere by d with v += d / dt, or change v to v' with x += (v' - v) dt.
    virtual Particles& particles_for_relaxation() = 0;
    // The step size from the next step on (FIRE's adaptive step); a caller keeps x - v dt by scaling v with
    // old dt / new dt. The job's step is dt() at construction.
    virtual void set_dt(double dt_s) = 0;
    virtual void set_group_velocity(int group, const Vec3& v) = 0;
    virtual void set_local_damping(double coefficient) = 0;
    virtual double local_damping() const = 0;
    virtual Vec3 group_force(int group) const = 0;  // force the specimen exerts on the group [N]
    virtual void set_probe(double face_z, double velocity_z) = 0;
    virtual double probe_face_z() const = 0;
    virtual double probe_force_z() const = 0;  // force the spheres exert on the probe, + upwards [N]
    virtual double kinetic_energy() const = 0;
    virtual double elastic_energy() const = 0;
    virtual double external_work() const = 0;
    virtual double time() const = 0;
    virtual double dt() const = 0;
    virtual double critical_timestep() const = 0;
    virtual std::uint64_t steps() const = 0;
    virtual std::uint64_t broken_bonds() const = 0;
    // Largest load-to-strength ratio of any intact bond at the last step (1 = about to break).
    virtual double max_bond_utilization() const = 0;
    // Smallest positive bond strength, min over bonds of (Cn A, Cs A) at construction [N]; infinity when no
    // bond has one.
    virtual double weakest_bond_strength_N() const = 0;
    virtual std::size_t bonds() const = 0;
    virtual BondForces bond_forces() const = 0;
    virtual const std::vector<std::uint32_t>& bond_a() const = 0;
    virtual const std::vector<std::uint32_t>& bond_b() const = 0;
    virtual std::string law_name() const = 0;
    virtual bool finite() const = 0;                     // every position and velocity is a finite number
    virtual std::size_t memory_bytes() const = 0;        // engine state held for this simulation
    virtual std::string kernel_name() const = 0;         // the step kernel that runs (bond_kernel.hpp)
    virtual std::size_t step_traffic_bytes() const = 0;  // lower bound of one step's memory traffic
    // The slot kernels' work shares per thread now (empty before a parallel step) and how often the adaptive
    // balance has moved them (thread_balance.hpp).
    virtual std::vector<double> thread_shares() const = 0;
    virtual std::size_t thread_rebalances() const = 0;
    // body(begin, end) over contiguous parts of [0, n), one per thread of the step, on the threads the step
    // runs on (a second set of threads, such as an OpenMP team, would spin against them between steps):
    // for per-sphere loops between steps (protocol/fire_relaxation.cpp). body must not throw.
    virtual void for_each_part(std::size_t n,
                               const std::function<void(std::size_t, std::size_t)>& body) const = 0;
};

std::unique_ptr<Simulation> make_simulation(const Material& material, const specimen::Specimen& specimen,
                                            const SimulationOptions& options);

// Names of the registered bond laws.
std::vector<std::string> bond_law_names();
// The values parameters.bond_law takes, in registration order: the registered names but those another
// parameter selects (cohesive-brittle+moments is cohesive-brittle with moment_transfer).
std::vector<std::string> bond_law_choices();
// parameters.bond_law's description: each law's summary from its registration.
std::string bond_law_description();

}  // namespace gmdem
