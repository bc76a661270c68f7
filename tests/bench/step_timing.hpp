#pragma once
// Shared by the benchmarks: build a specimen from a job-style JSON and time engine steps.
#include <chrono>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/simulation.hpp"
#include "engine/io/job_settings.hpp"
#include "engine/specimen/build.hpp"

namespace gmdem::bench {

struct BenchCase {
    std::string name;
    std::string kind;
    nlohmann::json specimen;
    std::string bond_law = "cohesive-brittle";  // "elastoplastic": the pre-yield extension below
    bool rotations = false;                     // parameters.rotations (the paper's runs block them)
    bool moments = false;                       // moment_transfer, rolling and twisting beta 0.5
};

inline Material table3_material() {
    Material m;
    m.particle_modulus_Pa = 3.0e9;
    m.density_kg_m3 = 940;
    m.stiffness_ratio = 0.3;
    m.normal_cohesion_Pa = m.shear_cohesion_Pa = 1.0e9;
    return m;
}

// Table 3 with the elastoplastic law as the discrepancy analysis fits it (pre-yield exponent n = 3, yield at
// 0.8 Cn A, slight hardening): a power per bond in tension per step.
inline Material elastoplastic_material() {
    Material m = table3_material();
    m.bond_law = "elastoplastic";
    m.nonlinearity_exponent = 3;
    m.yield_fraction = 0.8;
    m.hardening_ratio = 0.05;
    m.ultimate_plastic_strain = 0.5;
    return m;
}

struct Prepared {
    specimen::Specimen spec;
    std::unique_ptr<Simulation> sim;
};

inline Prepared prepare(const BenchCase& c, int threads, BondKernel kernel = BondKernel::Auto) {
    Prepared p;
    p.spec = specimen::build_specimen(c.kind, c.specimen);
    SimulationOptions o;
    o.threads = threads;
    o.kernel = kernel;
    o.probe = c.kind == "puncture";
    Material m = c.bond_law == "elastoplastic" ? elastoplastic_material() : table3_material();
    m.rotations = c.rotations || c.moments;
    if (c.moments) {
        m.moment_transfer = true;
        m.rolling_stiffness_beta = m.twisting_stiffness_beta = 0.5;
    }
    p.sim = make_simulation(m, p.spec, o);
    // A loaded state: pull the moving grip / push the probe a little so bonds carry force.
    if (o.probe) {
        double top = -1e300;
        for (std::size_t i = 0; i < p.spec.size(); ++i) top = std::max(top, p.spec.z[i] + p.spec.radius[i]);
        p.sim->set_probe(top, -0.5);
    } else {
        p.sim->set_group_velocity(kMoving, {0.5, 0, 0});
    }
    return p;
}

}  // namespace gmdem::bench
