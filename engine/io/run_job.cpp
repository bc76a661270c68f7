// gmdem::io::run_job: job JSON -> specimen, simulation, protocol -> summary, curve and result.h5.
#include <omp.h>
#include <chrono>
#include <cmath>
#include <numbers>

#include "engine/core/simulation.hpp"
#include "engine/io/job_runner.hpp"
#include "engine/io/job_settings.hpp"
#include "engine/io/result_file.hpp"
#include "engine/io/test_conditions.hpp"
#include "engine/protocol/puncture.hpp"
#include "engine/protocol/quasi_static_verdict.hpp"
#include "engine/protocol/tensile.hpp"
#include "engine/specimen/build.hpp"
#include "engine/version.hpp"

namespace gmdem::io {
namespace {

Snapshot to_result_snapshot(const protocol::Snapshot& s, const specimen::Specimen& spec,
                            double gauge_length_m) {
    Snapshot out;
    out.time_s = s.time_s;
    out.displacement_m = s.travel_m;
    out.strain = gauge_length_m > 0 ? s.travel_m / gauge_length_m : 0.0;
    out.x = s.x;
    out.y = s.y;
    out.z = s.z;
    out.ux = s.ux;
    out.uy = s.uy;
    out.uz = s.uz;
    out.radius = s.radius;
    out.tag.resize(spec.size());
    for (std::size_t i = 0; i < spec.size(); ++i) out.tag[i] = static_cast<std::uint8_t>(spec.tag[i]);
    out.bond_i = spec.bond_i;
    out.bond_j = spec.bond_j;
    out.bond_normal_force_N.resize(s.bonds.normal_N.size());
    for (std::size_t k = 0; k < s.bonds.normal_N.size(); ++k)
        out.bond_normal_force_N[k] = -s.bonds.normal_N[k];
    out.bond_shear_force_N = s.bonds.shear_N;
    out.bond_broken = s.bonds.broken;
    out.label = s.label;
    return out;
}

nlohmann::json curve_json(const protocol::LoadingResult& r, const specimen::Specimen& spec, bool tensile) {
    nlohmann::json c;
    if (tensile)
        c["columns"] = {"time_s",           "displacement_mm", "strain",       "strain_extensometer",
                        "force_N",          "reaction_N",      "broken_bonds", "kinetic_energy_J",
                        "elastic_energy_J", "external_work_J", "step"};
    else
        c["columns"] = {"time_s",           "displacement_mm",  "force_N",         "broken_bonds",
                        "kinetic_energy_J", "elastic_energy_J", "external_work_J", "step"};
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& p : r.curve) {
        if (tensile)
            rows.push_back({p.time_s, p.travel_m * 1e3, p.travel_m / spec.gauge_length, p.gauge_strain,
                            p.force_N, p.reaction_N, static_cast<double>(p.broken_bonds), p.kinetic_J,
                            p.elastic_J, p.work_J, static_cast<double>(p.step)});
        else
            rows.push_back({p.time_s, p.travel_m * 1e3, p.force_N, static_cast<double>(p.broken_bonds),
                            p.kinetic_J, p.elastic_J, p.work_J, static_cast<double>(p.step)});
    }
    c["rows"] = std::move(rows);
    return c;
}

// The index metrics, read at the highest force in equilibrium, with the dynamic maximum beside them.
void add_index_metrics(nlohmann::json& s, const protocol::LoadingResult& r, const specimen::Specimen& spec,
                       bool tensile, double qs_threshold) {
    const protocol::PeakReading peak = protocol::quasi_static_peak(r, qs_threshold);
    const protocol::PeakReading dynamic = protocol::dynamic_peak(r);
    s["peak_reading"] = peak.quasi_static ? "quasi-static" : "dynamic (no recorded state in equilibrium)";
    s["dynamic_peak"] = {
        {"force_N", dynamic.force_N}, {"displacement_mm", dynamic.travel_m * 1e3}, {"step", dynamic.step}};
    if (tensile) s["dynamic_peak"]["elongation_at_yield_extensometer"] = dynamic.gauge_strain;
    if (tensile) {
        const auto m = protocol::tensile_metrics(r, spec, peak, qs_threshold);
        s["peak_force_N"] = m.peak_force_N;
        s["yield_strength_kN_per_m"] = m.yield_strength_kN_per_m;
        s["elongation_at_yield"] = m.elongation_at_yield;
        s["elongation_at_yield_extensometer"] = m.elongation_at_yield_extensometer;
        s["secant_modulus_MPa"] = m.secant_modulus_MPa;
        s["initial_modulus_MPa"] = m.initial_modulus_MPa;
        s["displacement_at_peak_mm"] = m.displacement_at_peak_mm;
    } else {
        const auto m = protocol::puncture_metrics(peak);
        s["peak_force_N"] = m.puncture_resistance_N;
        s["puncture_resistance_N"] = m.puncture_resistance_N;
        s["displacement_at_peak_mm"] = m.displacement_at_peak_mm;
    }
}

nlohmann::json quasi_static_json(const protocol::LoadingResult& r, const protocol::LoadingOptions& lo,
                                 const specimen::Specimen& spec, const JobSettings& js, double qs_threshold) {
    const auto verdict = protocol::judge_quasi_static(r, lo, spec.sphere_diameter, qs_threshold);
    return {{"ke_to_elastic_at_peak", r.ke_to_elastic_at_peak},
            {"ke_to_elastic_max_pre_peak", r.ke_to_elastic_max_pre_peak},
            {"ke_to_elastic_max_pre_failure", r.ke_to_elastic_max_pre_failure},
            {"threshold", qs_threshold},
            {"samples_to_peak", verdict.samples_to_peak},
            {"speed_to_wave_speed", verdict.speed_to_wave_speed},
            {"failures", verdict.failures},
            {"passed", verdict.passed},
            {"method", lo.method == protocol::LoadingOptions::Method::Fire ? "fire" : "dynamic"},
            {"adaptive_speed", lo.adaptive},
            {"travel_at_slowdown_mm", r.travel_at_slowdown_m * 1e3},
            {"numerical_speed_mm_s", lo.speed_m_s * 1e3},
            {"physical_speed_mm_min", js.physical_speed_mm_min},
            {"note",
             "passed: kinetic / elastic energy before the first bond breaks below the threshold, enough "
             "recorded points to judge it, the boundary far slower than the elastic wave, no more kinetic "
             "than elastic energy at the peak (failures names each one missed). Halving "
             "numerical_speed_mm_s should move the peak by < 2 % (make validate checks it)"}};
}

nlohmann::json fire_json(const protocol::LoadingResult& r, const protocol::LoadingOptions& lo) {
    return {{"increments", r.increments},
            {"unconverged_increments", r.unconverged_increments},
            {"gave_way_increments", r.gave_way_increments},
            {"force_tolerance", lo.fire.force_tolerance},
            {"sphere_force_tolerance", lo.fire.sphere_force_tolerance},
            {"max_iterations", lo.fire.max_iterations},
            {"max_relative_residual_pre_peak", r.max_relative_residual_pre_peak},
            {"increment_mm", lo.increment_m * 1e3},
            {"elastic_increment_mm", lo.elastic_increment_m * 1e3},
            {"min_increment_mm", lo.min_increment_m * 1e3},
            {"note",
             "each increment is relaxed to static equilibrium (FIRE); steps count every force "
             "evaluation. Halving fire_increment_mm should move the peak by < 2 %"}};
}

nlohmann::json specimen_json(const specimen::Specimen& spec, bool tensile) {
    nlohmann::json s = {{"shape", spec.shape},
                        {"layers", spec.layers},
                        {"sphere_diameter_mm", spec.sphere_diameter * 1e3},
                        {"nominal_thickness_mm", spec.nominal_thickness * 1e3}};
    if (tensile) {
        s["narrow_width_mm"] = spec.narrow_width * 1e3;
        s["gauge_length_mm"] = spec.gauge_length * 1e3;
    } else {
        s["opening_diameter_mm"] = 2 * spec.opening_radius * 1e3;
    }
    return s;
}

protocol::LoadingHooks loading_hooks(const RunContext& ctx) {
    protocol::LoadingHooks hooks;
    hooks.cancel = ctx.cancel;
    if (ctx.on_progress) {
        hooks.progress = [&ctx](const protocol::LoadingProgress& p) {
            Progress pr;
            pr.fraction = p.fraction;
            pr.step = p.step;
            char buf[160];
            std::snprintf(buf, sizeof buf, "loading: travel %.3f mm, force %.4g N, peak %.4g N",
                          p.travel_m * 1e3, p.force_N, p.peak_force_N);
            pr.message = buf;
            ctx.on_progress(pr);
        };
    }
    return hooks;
}

}  // namespace

RunOutcome run_job(const nlohmann::json& job, const RunContext& ctx) {
    const auto wall_start = std::chrono::steady_clock::now();
    const JobSettings js = parse_job_settings(job);
    const bool tensile = js.kind == "tensile";

    specimen::Specimen spec;
    try {
        spec = specimen::build_specimen(js.kind, job.at("specimen"));
    } catch (const std::invalid_argument& e) {
        throw JobError(e.what());
    }
    Material material = js.material;
    apply_test_conditions(material, job, spec.gauge_length);  // physical rate, temperature, direction
    SimulationOptions sim_opt = js.simulation;
    sim_opt.threads = ctx.threads > 0 ? ctx.threads : js.simulation.threads;
    sim_opt.probe = !tensile;
    std::unique_ptr<Simulation> sim;
    try {
        sim = make_simulation(material, spec, sim_opt);
    } catch (const std::invalid_argument& e) {
        throw JobError(e.what());
    }

    std::unique_ptr<ResultFileWriter> writer;
    if (!ctx.artifact_dir.empty()) {
        std::filesystem::create_directories(ctx.artifact_dir);
        writer = std::make_unique<ResultFileWriter>(ctx.artifact_dir / "result.h5");
    }

    protocol::LoadingOptions lo = js.loading;
    if (tensile) {
        lo.max_travel_m = js.max_strain * spec.gauge_length;
        lo.snapshot_travels_m.clear();
        for (double e : js.snapshot_strains) lo.snapshot_travels_m.push_back(e * spec.gauge_length);
    }
    protocol::LoadingHooks hooks = loading_hooks(ctx);
    const double gauge = tensile ? spec.gauge_length : 0.0;
    if (writer)
        hooks.snapshot = [&](const protocol::Snapshot& s) {
            writer->add_snapshot(to_result_snapshot(s, spec, gauge));
        };

    std::unique_ptr<protocol::LoadingDriver> driver;
    if (tensile)
        driver = std::make_unique<protocol::TensileDriver>(spec);
    else
        driver = std::make_unique<protocol::PunctureDriver>();

    protocol::LoadingResult r;
    try {
        r = protocol::run_loading(*sim, *driver, lo, hooks);
    } catch (const protocol::InstabilityError& e) {
        throw JobError(e.what());
    }
    if (r.cancelled) throw JobCancelled();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

    nlohmann::json s;
    s["kind"] = js.kind;
    s["engine_version"] = engine_version();
    s["bond_law"] = sim->law_name();
    const double qs_threshold = 0.01;
    add_index_metrics(s, r, spec, tensile, qs_threshold);
    s["quasi_static"] = quasi_static_json(r, lo, spec, js, qs_threshold);
    if (lo.method == protocol::LoadingOptions::Method::Fire) s["fire"] = fire_json(r, lo);
    s["steps_to_peak"] = r.step_at_peak;
    s["broken_bonds"] = sim->broken_bonds();
    s["particles"] = spec.size();
    s["bonds"] = spec.bonds();
    s["steps"] = r.steps;
    s["wall_seconds"] = wall;
    s["threads"] = omp_get_max_threads();
    s["dt_s"] = r.dt_s;
    s["critical_dt_s"] = r.critical_dt_s;
    s["stop_reason"] = r.stop_reason;
    s["specimen"] = specimen_json(spec, tensile);
    if (job.contains("conditions")) s["conditions"] = job["conditions"];
    s["law_conditions"] = {
        {"physical_strain_rate_per_s", material.conditions.physical_strain_rate_per_s},
        {"temperature_C", material.conditions.temperature_C},
        {"direction_known", material.conditions.direction_known},
        {"machine_direction_deg", material.conditions.machine_direction_rad * 180 / std::numbers::pi}};

    RunOutcome out;
    out.summary = s;
    out.curve = curve_json(r, spec, tensile);
    if (writer) {
        writer->add_snapshot(
            to_result_snapshot(protocol::take_snapshot(*sim, "end", driver->travel(*sim)), spec, gauge));
        writer->write_curve(CurveTable::from_json(out.curve));
        writer->write_attributes(s);
        writer->close();
        out.artifacts = writer->artifact_names();
    }
    return out;
}

}  // namespace gmdem::io
