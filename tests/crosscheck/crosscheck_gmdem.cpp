// gmdem side of the YADE cross-checks (tests/crosscheck/run-crosscheck builds and runs it).
//
//   crosscheck_gmdem pair CASE.json OUT.json   two bonded spheres, the same record as yade_pair.py
//   crosscheck_gmdem specimen JOB.json OUT.csv  the job's specimen (centres, radii, grip tags) for
//   yade_strip.py
//
// The pair case drives the engine's compiled model (SimulationImpl, the engine's own test fixtures' model
// type) directly: A fixed, B kinematic at a constant velocity, no damping. Per step it reads B's displacement
// before the step (the positions the bond force is computed from) and the force the bond puts on B after it.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/material.hpp"
#include "engine/core/simulation_impl.hpp"
#include "engine/specimen/build.hpp"
#include "engine/specimen/specimen.hpp"

using namespace gmdem;
using nlohmann::json;

namespace {

using PairModel = SimulationImpl<CohesiveBrittleLaw<false>, false>;

json vec(const Vec3& v) {
    return json::array({v.x, v.y, v.z});
}

// The same record as yade_pair.py: Kn, Ks and the strengths of the bond, the bond forces at step small_step
// and their largest values while the bond holds, and B's displacement in the step the bond broke.

int run_pair(const std::string& in, const std::string& out_path) {
    const json cfg = json::parse(std::ifstream(in));
    Material m;
    m.particle_modulus_Pa = cfg.at("E_Pa");
    m.density_kg_m3 = cfg.at("density_kg_m3");
    m.stiffness_ratio = cfg.at("alpha");
    m.friction_angle_rad = cfg.at("friction_angle_deg").get<double>() * std::numbers::pi / 180;
    m.normal_cohesion_Pa = cfg.at("Cn_Pa");
    m.shear_cohesion_Pa = cfg.at("Cs_Pa");
    m.adhesion_area = AdhesionArea::Yade;
    m.avoid_granular_ratcheting = cfg.value("avoid_granular_ratcheting", true);
    const double r = cfg.at("radius_m");
    specimen::Specimen s;
    auto add = [&](double x, specimen::Tag t) {
        s.x.push_back(x);
        s.y.push_back(0);
        s.z.push_back(0);
        s.radius.push_back(r);
        s.tag.push_back(t);
        s.layer.push_back(0);
    };
    add(0, specimen::Tag::GripFixed);
    add(2 * r - cfg.value("precompression_m", 0.0), specimen::Tag::GripMoving);
    s.bond_i = {0};
    s.bond_j = {1};
    SimulationOptions o;
    o.local_damping = 0;
    o.threads = 1;
    PairModel sim(m, s, o);
    const auto& vv = cfg.at("velocity_m_s");
    sim.set_group_velocity(kFixed, Vec3{});
    sim.set_group_velocity(kMoving, Vec3{vv.at(0), vv.at(1), vv.at(2)});
    const long small_step = cfg.at("small_step");
    const long max_steps = cfg.at("max_steps");
    const Vec3 b0 = sim.particles().position(1);
    json rec = {{"broke", false}, {"peak_fn_tension", 0.0}, {"peak_fs", 0.0}, {"peak_f_on_b", 0.0}};
    const auto& c = sim.model().constants(0);
    rec["kn"] = c.kn;
    rec["ks"] = c.ks;
    rec["normal_adhesion"] = c.fn_max;
    rec["shear_adhesion"] = c.fs_max;
    rec["dt_s"] = sim.dt();
    for (long it = 0; it < max_steps; ++it) {
        const Vec3 xa = sim.particles().position(0), xb = sim.particles().position(1);
        const Vec3 u = xb - b0;
        const double un = 2 * r - norm(xb - xa);
        sim.step();
        if (sim.broken_bonds() > 0) {
            rec["broke"] = true;
            rec["u_at_break"] = vec(u);
            rec["steps"] = it + 1;
            break;
        }
        const Vec3 fb = sim.group_force(kMoving);
        const double fn = c.kn * un;  // > 0 compression, from the positions the step used
        const double fs = sim.model().bond_shear_force(0);
        rec["peak_fn_tension"] = std::max(rec["peak_fn_tension"].get<double>(), -fn);
        rec["peak_fs"] = std::max(rec["peak_fs"].get<double>(), fs);
        rec["peak_f_on_b"] = std::max(rec["peak_f_on_b"].get<double>(), norm(fb));
        rec["last_intact_fs"] = fs;
        rec["last_intact_fn"] = fn;
        if (it == 0) rec["fn_initial"] = fn;
        if (it == small_step) {
            rec["u_small"] = vec(u);
            rec["f_small"] = vec(fb);
            rec["fn_small"] = fn;
            rec["fs_small"] = fs;
        }
        rec["steps"] = it + 1;
    }
    std::ofstream(out_path) << rec.dump(1) << "\n";
    return 0;
}

int write_specimen(const std::string& in, const std::string& out_path) {
    const json job = json::parse(std::ifstream(in));
    const specimen::Specimen s = specimen::build_specimen(job.at("kind"), job.at("specimen"));
    std::ofstream f(out_path);
    f.precision(17);
    f << "# x_m,y_m,z_m,radius_m,tag (0 free, 1 fixed grip, 2 moving grip, 3 clamped); bonds " << s.bonds()
      << "; gauge_length_m " << s.gauge_length << "\n";
    for (std::size_t i = 0; i < s.size(); ++i)
        f << s.x[i] << "," << s.y[i] << "," << s.z[i] << "," << s.radius[i] << ","
          << static_cast<int>(s.tag[i]) << "\n";
    return f ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 4) {
        std::cerr << "usage: crosscheck_gmdem pair CASE.json OUT.json | specimen JOB.json OUT.csv\n";
        return 2;
    }
    const std::string cmd = argv[1];
    try {
        if (cmd == "pair") return run_pair(argv[2], argv[3]);
        if (cmd == "specimen") return write_specimen(argv[2], argv[3]);
    } catch (const std::exception& e) {
        std::cerr << "crosscheck_gmdem: " << e.what() << "\n";
        return 1;
    }
    std::cerr << "crosscheck_gmdem: unknown command '" << cmd << "'\n";
    return 2;
}
