#include "engine/io/job_settings.hpp"

#include <cmath>
#include <numbers>

#include "engine/io/job_runner.hpp"

namespace gmdem::io {
namespace {

double deg(double d) {
    return d * std::numbers::pi / 180.0;
}

template <class T>
T get_or(const nlohmann::json& obj, const char* key, T fallback) {
    if (!obj.is_object() || !obj.contains(key) || obj[key].is_null()) return fallback;
    return obj[key].get<T>();
}

const nlohmann::json& member(const nlohmann::json& obj, const char* key) {
    static const nlohmann::json empty = nlohmann::json::object();
    return obj.is_object() && obj.contains(key) ? obj[key] : empty;
}

}  // namespace

Material material_from_json(const nlohmann::json& raw) {
    const nlohmann::json p = complete_parameters(raw);
    Material m;
    auto required = [&](const char* key) {
        if (!p.contains(key) || !p[key].is_number())
            throw JobError(std::string("/parameters/") + key + ": required number missing");
        return p[key].get<double>();
    };
    m.bond_law = p.value("bond_law", "cohesive-brittle");
    m.particle_modulus_Pa = required("particle_modulus_Pa");
    m.density_kg_m3 = required("density_kg_m3");
    m.normal_cohesion_Pa = required("normal_cohesion_Pa");
    m.shear_cohesion_Pa = required("shear_cohesion_Pa");
    m.friction_angle_rad = deg(p.value("friction_angle_deg", 0.0));
    m.stiffness_ratio = p.value("stiffness_ratio", 0.3);
    const std::string area = p.value("adhesion_area", "yade");
    if (area == "yade")
        m.adhesion_area = AdhesionArea::Yade;
    else if (area == "paper")
        m.adhesion_area = AdhesionArea::Paper;
    else
        throw JobError("/parameters/adhesion_area: must be 'yade' or 'paper'");
    if (!p["avoid_granular_ratcheting"].is_boolean())
        throw JobError("/parameters/avoid_granular_ratcheting: must be true or false");
    m.avoid_granular_ratcheting = p["avoid_granular_ratcheting"].get<bool>();
    m.rotations = p.value("rotations", false);
    m.moment_transfer = p.value("moment_transfer", false);
    m.rolling_stiffness_beta = p.value("rolling_stiffness_beta", 0.0);
    m.twisting_stiffness_beta = p.value("twisting_stiffness_beta", 0.0);
    // Model extensions (schemas/parameters.schema.json); the defaults leave the paper's law.
    m.yield_fraction = p.value("yield_fraction", 1.0);
    m.hardening_ratio = p.value("hardening_ratio", 0.0);
    m.ultimate_plastic_strain = p.value("ultimate_plastic_strain", 0.0);
    m.nonlinearity_exponent = p.value("nonlinearity_exponent", 1.0);
    m.rate_exponent_strength = p.value("rate_exponent_strength", 0.0);
    m.rate_exponent_stiffness = p.value("rate_exponent_stiffness", 0.0);
    m.temperature_coefficient_strength_per_C = p.value("temperature_coefficient_strength_per_C", 0.0);
    m.temperature_coefficient_stiffness_per_C = p.value("temperature_coefficient_stiffness_per_C", 0.0);
    m.anisotropy_stiffness = p.value("anisotropy_stiffness", 0.0);
    m.anisotropy_strength = p.value("anisotropy_strength", 0.0);
    m.conditions.reference_strain_rate_per_s = p.value("reference_strain_rate_per_s", 0.025);
    m.conditions.reference_temperature_C = p.value("reference_temperature_C", 23.0);
    if (!(m.yield_fraction > 0 && m.yield_fraction <= 1))
        throw JobError("/parameters/yield_fraction: must be in (0, 1]");
    if (!(m.hardening_ratio < 1)) throw JobError("/parameters/hardening_ratio: must be < 1");
    if (!(m.ultimate_plastic_strain >= 0))
        throw JobError("/parameters/ultimate_plastic_strain: must be >= 0");
    if (!(m.nonlinearity_exponent >= 1)) throw JobError("/parameters/nonlinearity_exponent: must be >= 1");
    if (!(std::abs(m.anisotropy_stiffness) < 1))
        throw JobError("/parameters/anisotropy_stiffness: must be in (-1, 1)");
    if (!(std::abs(m.anisotropy_strength) < 1))
        throw JobError("/parameters/anisotropy_strength: must be in (-1, 1)");
    if (!(m.conditions.reference_strain_rate_per_s > 0))
        throw JobError("/parameters/reference_strain_rate_per_s: must be > 0");
    if (!(m.particle_modulus_Pa > 0)) throw JobError("/parameters/particle_modulus_Pa: must be > 0");
    if (!(m.density_kg_m3 > 0)) throw JobError("/parameters/density_kg_m3: must be > 0");
    return m;
}

JobSettings parse_job_settings(const nlohmann::json& job) {
    JobSettings s;
    s.kind = job.at("kind").get<std::string>();
    if (s.kind != "tensile" && s.kind != "puncture")
        throw JobError("/kind: run_job handles tensile and puncture jobs");
    const nlohmann::json& params = member(job, "parameters");
    if (!params.is_object() || !params.contains("inline"))
        throw JobError("/parameters: must be resolved to {\"inline\": {...}} before running");
    s.material = material_from_json(params["inline"]);

    const nlohmann::json& num = member(job, "numerics");
    s.simulation.local_damping = get_or(num, "local_damping", 0.2);
    s.simulation.viscous_damping_per_s = get_or(num, "viscous_damping_per_s", 0.0);
    s.simulation.timestep_safety = get_or(num, "timestep_safety", 0.7);
    s.simulation.mass_scaling = get_or(num, "mass_scaling", 1.0);
    s.simulation.threads = get_or(num, "threads", 0);
    s.loading.record_every = get_or<std::uint64_t>(num, "record_every_steps", 0);
    s.loading.max_steps = get_or<std::uint64_t>(num, "max_steps", 20'000'000);
    s.snapshot_strains = get_or(num, "snapshot_strains", std::vector<double>{});
    for (double mm : get_or(num, "snapshot_displacements_mm", std::vector<double>{}))
        s.loading.snapshot_travels_m.push_back(mm * 1e-3);

    const nlohmann::json& ld = member(job, "loading");
    s.loading.speed_m_s = get_or(ld, "numerical_speed_mm_s", 500.0) * 1e-3;
    s.physical_speed_mm_min = get_or(ld, "physical_speed_mm_min", s.kind == "tensile" ? 50.0 : 300.0);
    s.loading.ramp_fraction = get_or(ld, "ramp_fraction", 0.02);
    s.loading.stop_force_fraction = get_or(ld, "stop_force_fraction", 0.5);
    s.max_strain = get_or(ld, "max_strain", 0.5);
    s.loading.adaptive = get_or(ld, "adaptive_speed", false);
    s.loading.fast_factor = get_or(ld, "adaptive_fast_factor", 10.0);
    s.loading.slow_utilization = get_or(ld, "adaptive_slow_utilization", 0.8);
    s.loading.fast_local_damping = get_or(ld, "adaptive_fast_damping", -1.0);
    s.loading.max_travel_m = get_or(ld, "max_displacement_mm", 30.0) * 1e-3;
    if (!(s.loading.speed_m_s > 0)) throw JobError("/loading/numerical_speed_mm_s: must be > 0");
    const std::string method = get_or(ld, "method", std::string("dynamic"));
    if (method == "dynamic")
        s.loading.method = protocol::LoadingOptions::Method::Dynamic;
    else if (method == "fire")
        s.loading.method = protocol::LoadingOptions::Method::Fire;
    else
        throw JobError("/loading/method: must be 'dynamic' or 'fire', not '" + method + "'");
    s.loading.increment_m = get_or(ld, "fire_increment_mm", 0.005) * 1e-3;
    s.loading.elastic_increment_m = get_or(ld, "fire_elastic_increment_mm", 0.5) * 1e-3;
    s.loading.min_increment_m = get_or(ld, "fire_min_increment_mm", 1e-5) * 1e-3;
    s.loading.fire.force_tolerance = get_or(ld, "fire_force_tolerance", 1e-4);
    s.loading.fire.sphere_force_tolerance = get_or(ld, "fire_sphere_force_tolerance", 1e-3);
    s.loading.fire.max_iterations = get_or<std::uint64_t>(ld, "fire_max_iterations", 20'000);
    if (!(s.loading.increment_m > 0)) throw JobError("/loading/fire_increment_mm: must be > 0");
    if (!(s.loading.min_increment_m > 0 && s.loading.min_increment_m <= s.loading.increment_m))
        throw JobError("/loading/fire_min_increment_mm: must be in (0, fire_increment_mm]");
    if (!(s.loading.elastic_increment_m >= s.loading.increment_m))
        throw JobError("/loading/fire_elastic_increment_mm: must be >= fire_increment_mm");
    if (!(s.loading.fire.force_tolerance > 0 && s.loading.fire.force_tolerance < 1))
        throw JobError("/loading/fire_force_tolerance: must be in (0, 1)");
    if (!(s.loading.fire.sphere_force_tolerance > 0 && s.loading.fire.sphere_force_tolerance < 1))
        throw JobError("/loading/fire_sphere_force_tolerance: must be in (0, 1)");
    if (s.loading.fire.max_iterations == 0) throw JobError("/loading/fire_max_iterations: must be >= 1");

    const nlohmann::json& pr = member(job, "probe");
    s.simulation.probe_geometry.radius_m = 0.5 * get_or(pr, "diameter_mm", 8.0) * 1e-3;
    s.simulation.probe_geometry.chamfer_m = get_or(pr, "chamfer_mm", 0.8) * 1e-3;
    s.simulation.probe_friction_angle_rad = deg(get_or(pr, "friction_angle_deg", 0.0));
    s.simulation.probe_stiffness_factor = get_or(pr, "stiffness_factor", 2.0);
    if (s.simulation.probe_geometry.chamfer_m >= s.simulation.probe_geometry.radius_m)
        throw JobError("/probe/chamfer_mm: must be smaller than the probe radius");
    return s;
}

}  // namespace gmdem::io
